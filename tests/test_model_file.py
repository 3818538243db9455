"""Model files: bit-identical round trips and specific errors for bad files."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest

import psdm

from conftest import random_demo


def _trained(rng, cls=psdm.PredictiveSDM, **kw):
    demo = random_demo(rng, 60, 6, 2)
    mem = cls(locations=40, input_dim=6, output_dim=2, seed=2, **kw)
    return mem.fit([demo], epochs=2), demo


@pytest.mark.parametrize(
    ("cls", "kw"),
    [
        (psdm.PredictiveSDM, {"history": 3, "gamma": "learned"}),
        (psdm.PredictiveSDM, {"history": 2, "gamma": [0.5, 0.25, 0.25], "schedule": "linear"}),
        (psdm.SelfOrganizingSDM, {"beta": 0.35, "init": "random"}),
    ],
)
def test_round_trip_is_bit_identical(tmp_path, rng, cls, kw):
    mem, (P, _) = _trained(rng, cls, **kw)
    path = tmp_path / "model.psdm"
    mem.save(path, metadata={"scaler": [1.0, 2.0], "note": "x"})
    back = psdm.load(path)
    assert type(back) is cls
    assert back.get_params() == mem.get_params()
    assert back.metadata == {"scaler": [1.0, 2.0], "note": "x"}
    assert back.temperature == mem.temperature and back.steps_trained == mem.steps_trained
    for name in ("addresses", "counts"):
        np.testing.assert_array_equal(getattr(back, name), getattr(mem, name))
    np.testing.assert_array_equal(back.predict(P), mem.predict(P))
    if cls is psdm.PredictiveSDM:
        np.testing.assert_array_equal(back.banks, mem.banks)
        np.testing.assert_array_equal(back.gamma, mem.gamma)
        assert back.gamma_mode == mem.gamma_mode
    # Training on from the loaded memory continues identically.
    mem.partial_fit(P[0], np.zeros(2))
    back.partial_fit(P[0], np.zeros(2))
    np.testing.assert_array_equal(back.addresses, mem.addresses)


def test_kanerva_round_trip(tmp_path):
    k = psdm.KanervaSDM(locations=2000, address_bits=100, data_bits=20, radius=40, seed=5)
    rng = np.random.default_rng(0)
    A = rng.integers(0, 2, (15, 100))
    D = rng.integers(0, 2, (15, 20))
    k.write_many(A, D)
    k.save(tmp_path / "k.psdm")
    back = psdm.load(tmp_path / "k.psdm")
    assert isinstance(back, psdm.KanervaSDM) and back.radius == 40
    np.testing.assert_array_equal(back.counters, k.counters)
    np.testing.assert_array_equal(back.addresses, k.addresses)
    np.testing.assert_array_equal(back.read_many(A), k.read_many(A))


def _rewrite_header(data: bytes, edit) -> bytes:
    """Re-encodes a safetensors file with its psdm header changed by `edit`."""
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8 : 8 + n])
    meta = json.loads(header["__metadata__"]["psdm"])
    edit(meta)
    header["__metadata__"]["psdm"] = json.dumps(meta)
    raw = json.dumps(header).encode()
    raw += b" " * (-len(raw) % 8)
    return struct.pack("<Q", len(raw)) + raw + data[8 + n :]


def test_truncated_file(tmp_path, rng):
    mem, _ = _trained(rng)
    path = tmp_path / "m.psdm"
    mem.save(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(psdm.ModelFileError, match="truncated"):
        psdm.load(path)


def test_foreign_files(tmp_path):
    text = tmp_path / "notes.txt"
    text.write_text("hello, not a model")
    with pytest.raises(psdm.ModelFileError, match="notes.txt"):
        psdm.load(text)
    # A valid safetensors file, but not one of ours.
    raw = json.dumps({"x": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]}}).encode()
    raw += b" " * (-len(raw) % 8)
    other = tmp_path / "other.safetensors"
    other.write_bytes(struct.pack("<Q", len(raw)) + raw + b"\0\0\0\0")
    with pytest.raises(psdm.ModelFileError, match="not a psdm model"):
        psdm.load(other)


def test_newer_format_version(tmp_path, rng):
    mem, _ = _trained(rng)
    path = tmp_path / "m.psdm"
    mem.save(path)
    path.write_bytes(_rewrite_header(path.read_bytes(), lambda m: m.update(format_version=99)))
    with pytest.raises(psdm.ModelVersionError, match="format version 99.*upgrade psdm"):
        psdm.load(path)
    assert issubclass(psdm.ModelVersionError, psdm.ModelFileError)


def test_inconsistent_header(tmp_path, rng):
    mem, _ = _trained(rng)
    path = tmp_path / "m.psdm"
    mem.save(path)
    path.write_bytes(_rewrite_header(path.read_bytes(), lambda m: m["config"].update(locations=41)))
    with pytest.raises(psdm.ModelFileError, match="array 'addresses'"):
        psdm.load(path)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.psdm"):
        psdm.load(tmp_path / "nope.psdm")


def test_save_is_atomic_and_leaves_no_temporary(tmp_path, rng):
    mem, _ = _trained(rng)
    path = tmp_path / "m.psdm"
    mem.save(path)
    mem.save(path)  # overwrite in place
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.psdm"]
    with pytest.raises(OSError):
        mem.save(tmp_path / "no-such-dir" / "m.psdm")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.psdm"]


def test_memories_and_navigators_pickle_through_their_model_file(rng):
    """Ray's object store and joblib pickle them (its `__reduce__`, psdm.memories): the same outputs after."""
    import pickle

    P, M = rng.normal(size=(60, 4)), rng.normal(size=(60, 2))
    so = psdm.SelfOrganizingSDM(locations=16, input_dim=4, output_dim=2, seed=0).fit(P, M)
    pr = psdm.PredictiveSDM(locations=16, input_dim=4, output_dim=2, history=2, seed=0).fit(P, M)
    nn = psdm.NearestNeighbour(input_dim=4, output_dim=2).fit(P, M)
    for mem in (so, pr, nn):
        back = pickle.loads(pickle.dumps(mem))
        assert type(back) is type(mem)
        np.testing.assert_array_equal(back.predict(P), mem.predict(P))
    bits = rng.integers(0, 2, size=(8, 64), dtype=np.uint8)
    k = psdm.KanervaSDM(locations=32, address_bits=64, data_bits=64, radius=28, seed=1)
    k.write_many(bits, bits)
    back = pickle.loads(pickle.dumps(k))
    np.testing.assert_array_equal(back.read_many(bits), k.read_many(bits))


def test_a_header_that_lies_is_refused(tmp_path, rng):
    """Version 0, a deleted checksum (version 2 files must carry one) and an absurd
    context lag in a navigator's header are ModelFileErrors, not loaded models."""
    mem, _ = _trained(rng)
    path = tmp_path / "m.psdm"
    mem.save(path)
    good = path.read_bytes()
    path.write_bytes(_rewrite_header(good, lambda m: m.update(format_version=0)))
    with pytest.raises(psdm.ModelFileError, match="format_version 0"):
        psdm.load(path)
    path.write_bytes(_rewrite_header(good, lambda m: m.pop("checksum")))
    with pytest.raises(psdm.ModelFileError, match="no checksum"):
        psdm.load(path)
    # A version 1 file (written before the checksum) without one still loads.
    path.write_bytes(_rewrite_header(good, lambda m: (m.pop("checksum"), m.update(format_version=1))))
    assert psdm.load(path).steps_trained == mem.steps_trained


def test_an_absurd_context_lag_is_refused(tmp_path):
    arena = psdm.Arena.load(Path(__file__).parent / "data" / "small.toml")
    demos = [arena.record(r, seed=i) for i, r in enumerate(arena.route_names)]
    nav = psdm.Navigator.fit(psdm.SelfOrganizingSDM(locations=16, input_dim=32), demos, context_lag=3)
    path = tmp_path / "nav.psdm"
    nav.save(path)

    def absurd(m):  # type: ignore[no-untyped-def]
        m["user"]["navigator"]["context_lag"] = 10**15

    path.write_bytes(_rewrite_header(path.read_bytes(), absurd))
    with pytest.raises(psdm.PsdmError, match="context_lag"):
        psdm.Navigator.load(path)
