"""The navigator's context address: [p_t, p_{t-L}] built step by step, checked
against a numpy transcription, through fit, act/predict, save/load and the CLI."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import psdm

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "data" / "small.toml"


@pytest.fixture(scope="module")
def demos() -> list[psdm.Demonstration]:
    arena = psdm.Arena.load(SMALL)
    return [arena.record(r, noise=True, seed=s) for r in arena.route_names for s in (1, 2)]


def context_addresses(p: np.ndarray, center: np.ndarray, scale: np.ndarray, lag: int) -> np.ndarray:
    """Independent transcription: row t is [(p_t - c)/s, (p_{max(t-L, 0)} - c)/s]."""
    q = (p - center) / scale
    back = np.maximum(np.arange(len(q)) - lag, 0)
    return np.hstack([q, q[back]])


def test_address_dim():
    assert psdm.address_dim(0) == 16
    assert psdm.address_dim(1) == psdm.address_dim(24) == 32


@pytest.mark.parametrize("lag", [1, 5])
def test_navigator_addresses_match_numpy(demos, lag):
    mem = psdm.PredictiveSDM(locations=48, input_dim=32, history=3, seed=0)
    nav = psdm.Navigator.fit(mem, demos, epochs=1, context_lag=lag)
    assert nav.context_lag == lag
    trained = nav.memory
    # Training saw the same addresses: refitting the memory on the numpy addresses
    # gives the same memory bit for bit.
    c, s = nav.perception_center, nav.perception_scale
    ms, mc = nav.motor_scale, nav.motor_center
    ref = psdm.PredictiveSDM(locations=48, input_dim=32, history=3, seed=0)
    ref.fit([(context_addresses(d.perception, c, s, lag), (d.motor - mc) / ms) for d in demos], epochs=1)
    np.testing.assert_array_equal(trained.addresses, ref.addresses)
    np.testing.assert_array_equal(trained.banks, ref.banks)
    # Navigation builds the same addresses step by step.
    d = demos[0]
    want = ref.predict(context_addresses(d.perception, c, s, lag)) * ms + mc
    np.testing.assert_allclose(nav.predict(d.perception), want, rtol=0, atol=1e-12)
    nav.reset()
    stepped = np.array([nav.act(p) for p in d.perception])
    np.testing.assert_allclose(stepped, want, rtol=0, atol=1e-12)


def test_context_changes_the_output(demos):
    """With a lag the output at a step depends on the perception L steps back."""
    nav = psdm.Navigator.fit(psdm.NearestNeighbour(input_dim=32), demos, context_lag=4)
    p = demos[0].perception
    a = nav.predict(p[10:20])
    # The same last 4 perceptions; their context (4 back) is p[14:16] in one, p[44:46] in the other.
    b = nav.predict(np.vstack([p[40:46], p[16:20]]))
    assert not np.allclose(a[-2:], b[-2:])
    flat = psdm.Navigator.fit(psdm.NearestNeighbour(), demos)
    np.testing.assert_array_equal(flat.predict(p[10:20])[-4:], flat.predict(np.vstack([p[40:46], p[16:20]]))[-4:])


def test_save_load_keeps_the_lag(demos, tmp_path):
    nav = psdm.Navigator.fit(psdm.SelfOrganizingSDM(locations=32, input_dim=32, seed=0), demos, context_lag=3)
    nav.save(tmp_path / "m.psdm")
    back = psdm.Navigator.load(tmp_path / "m.psdm")
    assert back.context_lag == 3
    p = demos[1].perception
    np.testing.assert_array_equal(back.predict(p), nav.predict(p))


def test_files_without_a_lag_load_with_0_and_a_bad_lag_is_refused(demos, tmp_path):
    from test_model_file import _rewrite_header

    nav = psdm.Navigator.fit(psdm.SelfOrganizingSDM(locations=32, seed=0), demos)
    nav.save(tmp_path / "m.psdm")
    data = (tmp_path / "m.psdm").read_bytes()
    (tmp_path / "old.psdm").write_bytes(_rewrite_header(data, lambda m: m["user"]["navigator"].pop("context_lag")))
    old = psdm.Navigator.load(tmp_path / "old.psdm")
    assert old.context_lag == 0
    np.testing.assert_array_equal(old.predict(demos[0].perception), nav.predict(demos[0].perception))
    bad = _rewrite_header(data, lambda m: m["user"]["navigator"].update(context_lag=-2))
    (tmp_path / "bad.psdm").write_bytes(bad)
    with pytest.raises(psdm.ModelFileError, match="context_lag is not a non-negative integer"):
        psdm.Navigator.load(tmp_path / "bad.psdm")
    # A lag that does not fit the memory's input_dim is refused with the memory's error.
    (tmp_path / "odd.psdm").write_bytes(_rewrite_header(data, lambda m: m["user"]["navigator"].update(context_lag=4)))
    with pytest.raises(psdm.ModelFileError, match="odd.psdm.*input_dim is 16"):
        psdm.Navigator.load(tmp_path / "odd.psdm")


def test_wrong_input_dim_is_one_clear_error(demos):
    with pytest.raises(psdm.ParameterError, match="context_lag 6 of perceptions of 16 values .* needs 32"):
        psdm.Navigator.fit(psdm.SelfOrganizingSDM(locations=16, seed=0), demos, context_lag=6)
    with pytest.raises(psdm.PsdmError, match="input_dim is 32"):
        psdm.Navigator(psdm.SelfOrganizingSDM(locations=16, input_dim=32, seed=0))


def test_cli_train_with_context(tmp_path):
    model, run = tmp_path / "m.psdm", tmp_path / "run.json"
    base = [sys.executable, "-m", "psdm_cli"]
    fast = ["--locations", "64", "--epochs", "1", "--demos-per-route", "1"]
    r = subprocess.run(
        [*base, "train", str(SMALL), "-o", str(model), "--context-lag", "8", "--quiet", *fast],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    assert psdm.Navigator.load(model).context_lag == 8
    start = ",".join(str(v) for v in psdm.Arena.load(SMALL).start_pose(psdm.Arena.load(SMALL).route_names[0]))
    r = subprocess.run(
        [*base, "navigate", str(model), str(SMALL), "--start", start, "-o", str(run), "--quiet"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    r = subprocess.run(
        [*base, "train", str(SMALL), "-o", str(model), "--context-lag", "-1", "--quiet", *fast],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 2 and "context_lag = -1" in r.stderr
