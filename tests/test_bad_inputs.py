"""A generated corpus of bad inputs for every parser (issue 13, "make it stay fixed").

Valid files of each kind (arena TOML, CSV and NPZ logs, model files, run.json) are
mutated by hypothesis: values replaced by odd ones, lines or keys dropped, bytes
flipped, files cut short. For every case the CLI ends with exit status 0 (the
mutation left a valid file) or 2 with one ``psdm: error:`` line on stderr, never a
traceback, and leaves no output file when it fails; the Python API returns or raises
a ``psdm.PsdmError`` (a missing file is an ``OSError``). The CLI runs in-process
(typer's runner) so that the corpus fits CI: its size is the sum of the
``max_examples`` below (500 cases), about 7 s on a 2-core machine.
"""

from __future__ import annotations

import io
import json
import re
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import psdm
from psdm_cli.main import app

ROOT = Path(__file__).resolve().parents[1]
SMALL = (ROOT / "tests" / "data" / "small.toml").read_text()
RUNNER = CliRunner()
# The same 500 cases on every run (derandomize): CI reproduces what it reports.
CORPUS = settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

ODD = st.sampled_from(
    ["nan", "inf", "-inf", "-1", "0", "1e308", "-1e308", "99999999999999999999", "[]", "[1.0, 2.0, 3.0]", '"x"', "true"]
)


def cli(*args: object) -> tuple[int, str]:
    """Runs psdm in-process; fails the test on a traceback or an unexpected status."""
    r = RUNNER.invoke(app, [str(a) for a in args])
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        raise AssertionError(f"psdm {' '.join(map(str, args))} raised {r.exception!r}") from r.exception
    assert "Traceback" not in r.stderr and "Traceback" not in r.stdout
    assert r.exit_code in (0, 2), (r.exit_code, r.stderr)
    if r.exit_code == 2:
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("psdm: error:"), r.stderr
    return r.exit_code, r.stderr


def api(call, *args, **kwargs):  # type: ignore[no-untyped-def]
    """The Python API: a value, or a PsdmError, nothing else."""
    try:
        return call(*args, **kwargs)
    except psdm.PsdmError:
        return None


class Files(dict[str, bytes]):
    """The valid files by name; a short repr, since hypothesis prints the arguments."""

    def __repr__(self) -> str:
        return f"<valid {', '.join(self)}>"


def cli_output(out: Path, *args: object) -> None:
    """Runs psdm (as `cli`) with `-o out` after `args`: the output exists if and
    only if the command succeeded; it is removed for the next example."""
    code, _ = cli(*args, "-o", out)
    assert out.exists() == (code == 0)
    out.unlink(missing_ok=True)


def train_on_log(tmp_path: Path, data: bytes, suffix: str) -> None:
    """A log of these bytes through the Python API and `psdm train --log`."""
    path = tmp_path / f"log{suffix}"
    path.write_bytes(data)
    api(psdm.load_log, path)
    cli_output(tmp_path / "m.psdm", "train", "--log", path, "--memory", "self-organizing", "--locations", 8)


@pytest.fixture(scope="module")
def valid(tmp_path_factory: pytest.TempPathFactory) -> Files:
    """One valid file of every kind."""
    d = tmp_path_factory.mktemp("valid")
    arena = d / "small.toml"
    arena.write_text(SMALL)
    a = psdm.Arena.load(arena)
    demo = a.record("up")
    psdm.save_log(demo, d / "up.csv")
    psdm.save_log(demo, d / "up.npz")
    assert cli("train", arena, "-o", d / "m.psdm", "--memory", "self-organizing", "--locations", 16)[0] == 0
    assert (
        cli("navigate", d / "m.psdm", arena, "--start", "0.8,0.8,0.8", "-o", d / "run.json", "--max-steps", 20)[0] == 0
    )
    return Files({name: (d / name).read_bytes() for name in ("small.toml", "up.csv", "up.npz", "m.psdm", "run.json")})


def _replace_value(text: str, line: int, value: str) -> str:
    lines = text.splitlines()
    i = line % len(lines)
    if "=" in lines[i]:
        key = lines[i].split("=", 1)[0]
        lines[i] = f"{key}= {value}"
    return "\n".join(lines) + "\n"


def _flip(data: bytes, at: float, bit: int) -> bytes:
    b = bytearray(data)
    b[min(int(at * len(b)), len(b) - 1)] ^= 1 << bit
    return bytes(b)


@CORPUS
@given(line=st.integers(0, 200), value=ODD, cut=st.floats(0.0, 1.0), how=st.sampled_from(["value", "cut", "drop"]))
def test_arena_files(tmp_path: Path, line: int, value: str, cut: float, how: str) -> None:
    if how == "value":
        text = _replace_value(SMALL, line, value)
    elif how == "cut":
        text = SMALL[: int(cut * len(SMALL))]
    else:
        lines = SMALL.splitlines()
        text = "\n".join(ln for i, ln in enumerate(lines) if i != line % len(lines))
    path = tmp_path / "arena.toml"
    path.write_text(text)
    api(psdm.Arena.from_toml, text, "arena.toml")
    cli_output(tmp_path / "out.csv", "record", path, "--route", "up")


@CORPUS
@given(row=st.integers(0, 400), col=st.integers(0, 30), value=ODD, how=st.sampled_from(["cell", "cut", "bytes"]))
def test_csv_logs(tmp_path: Path, valid: dict[str, bytes], row: int, col: int, value: str, how: str) -> None:
    text = valid["up.csv"].decode()
    if how == "cell":
        rows = [r.split(",") for r in text.splitlines()]
        r = rows[row % len(rows)]
        r[col % len(r)] = value
        data = "\n".join(",".join(r) for r in rows).encode()
    elif how == "cut":
        data = text[: (row * 97) % len(text)].encode()
    else:
        data = text[:200].encode() + bytes(range(128, 256)) + text[200:].encode()
    train_on_log(tmp_path, data, ".csv")


def _npz(arrays: dict[str, np.ndarray]) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


@CORPUS
@given(
    how=st.sampled_from(["flip", "cut", "shape", "nan", "drop", "dtype"]),
    at=st.floats(0.0, 1.0),
    bit=st.integers(0, 7),
    key=st.sampled_from(["perception", "motor", "pose", "time"]),
)
def test_npz_logs(tmp_path: Path, valid: dict[str, bytes], how: str, at: float, bit: int, key: str) -> None:
    raw = valid["up.npz"]
    with zipfile.ZipFile(io.BytesIO(raw)) as z, np.load(io.BytesIO(raw)) as f:
        assert z.testzip() is None
        arrays = {k: f[k] for k in f.files}
    if how == "flip":
        data = _flip(raw, at, bit)
    elif how == "cut":
        data = raw[: int(at * len(raw))]
    elif how == "shape":
        data = _npz(arrays | {key: arrays[key][:, :1] if arrays[key].ndim == 2 else arrays[key][:-3]})
    elif how == "nan":
        bad = arrays[key].astype(np.float64).copy()
        bad.flat[int(at * (bad.size - 1))] = np.nan
        data = _npz(arrays | {key: bad})
    elif how == "drop":
        data = _npz({k: v for k, v in arrays.items() if k != key})
    else:
        data = _npz(arrays | {key: arrays[key].astype(str)})
    train_on_log(tmp_path, data, ".npz")


@CORPUS
@given(how=st.sampled_from(["flip", "cut", "header-length", "nan"]), at=st.floats(0.0, 1.0), bit=st.integers(0, 7))
def test_model_files(tmp_path: Path, valid: dict[str, bytes], how: str, at: float, bit: int) -> None:
    raw = valid["m.psdm"]
    header = int.from_bytes(raw[:8], "little")
    if how == "flip":
        data = _flip(raw, at, bit)
    elif how == "cut":  # at least one byte short
        data = raw[: int(at * (len(raw) - 1))]
    elif how == "header-length":
        data = (header + 1 + int(at * 1000)).to_bytes(8, "little") + raw[8:]
    else:  # a NaN written over one f64 of the data (the checksum or the finiteness check refuses it)
        start = 8 + header
        i = start + 8 * int(at * ((len(raw) - start) // 8 - 1))
        data = raw[:i] + np.array([np.nan]).tobytes() + raw[i + 8 :]
    path = tmp_path / "m.psdm"
    path.write_bytes(data)
    loaded = api(psdm.Navigator.load, path)
    assert loaded is None or how == "flip"  # only a flip inside the JSON header can leave a valid file
    out = tmp_path / "run.json"
    arena = tmp_path / "small.toml"
    arena.write_text(SMALL)
    cli_output(out, "navigate", path, arena, "--start", "0.8,0.8,0.8", "--max-steps", 5)


def _odd_json() -> st.SearchStrategy[object]:
    return st.one_of(
        st.none(),
        st.booleans(),
        st.integers(),
        st.floats(allow_nan=False),
        st.text(max_size=5),
        st.just([]),
        st.just({}),
    )


@CORPUS
@given(how=st.sampled_from(["drop", "value", "cut", "kind"]), key=st.integers(0, 50), value=_odd_json())
def test_run_json_for_show(tmp_path: Path, valid: dict[str, bytes], how: str, key: int, value: object) -> None:
    doc = json.loads(valid["run.json"])
    paths = _paths(doc)
    target = paths[key % len(paths)]
    if how == "drop":
        _set(doc, target, None, delete=True)
        text = json.dumps(doc)
    elif how == "value":
        _set(doc, target, value)
        text = json.dumps(doc)
    elif how == "cut":
        raw = json.dumps(doc)
        text = raw[: (key * 131) % len(raw)]
    else:
        doc["kind"] = value
        text = json.dumps(doc)
    path = tmp_path / "run.json"
    path.write_text(text)
    cli_output(tmp_path / "x.svg", "show", path)


def _paths(doc: object, prefix: tuple[object, ...] = ()) -> list[tuple[object, ...]]:
    """Every key path of a JSON document (lists: their first item only)."""
    out: list[tuple[object, ...]] = []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out.append((*prefix, k))
            out += _paths(v, (*prefix, k))
    elif isinstance(doc, list) and doc:
        out.append((*prefix, 0))
        out += _paths(doc[0], (*prefix, 0))
    return out


def _set(doc: object, path: tuple[object, ...], value: object, delete: bool = False) -> None:
    node = doc
    for k in path[:-1]:
        node = node[k]  # type: ignore[index]
    if delete:
        del node[path[-1]]  # type: ignore[attr-defined]
    else:
        node[path[-1]] = value  # type: ignore[index]


def test_the_corpus_would_catch_a_traceback(tmp_path: Path, valid: dict[str, bytes], monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """The harness itself: a command that raises is reported, not passed."""
    path = tmp_path / "run.json"
    path.write_bytes(valid["run.json"])
    assert cli("show", path, "-o", tmp_path / "ok.svg")[0] == 0

    def boom(*_: object) -> None:
        raise RuntimeError("a bug")

    monkeypatch.setattr(psdm, "save_svg", boom)
    with pytest.raises(AssertionError, match="raised RuntimeError"):
        cli("show", path, "-o", tmp_path / "x.svg")
    assert re.match(r"psdm: error:", cli("show", ROOT / "README.md", "-o", tmp_path / "never.svg")[1])


HOSTILE_JSON = [
    "[" * 100_000 + "]" * 100_000,  # nesting deeper than any parser's stack
    '{"kind": "run", "seed": ' + "9" * 5000 + "}",  # an integer of 5,000 digits
    '{"kind": "run", "trajectory": {"poses": [[1e999, 0, 0]]}}',
    '{"kind": "run"}',
    '{"suites": [{"suite": "sweep"}]}',  # a sweep without results
    '{"suites": [{"suite": "aliasing", "results": [{"method": 3}]}]}',
    '{"suites": "x", "aggregates": 5}',
    '{"kind": "run", "metrics": {"outcome": []}, "trajectory": {"poses": "x"}, "arena": {"toml": 7}}',
]


@pytest.mark.parametrize("text", HOSTILE_JSON, ids=range(len(HOSTILE_JSON)))
def test_hostile_json_for_show_is_one_line(tmp_path: Path, text: str) -> None:
    path = tmp_path / "doc.json"
    path.write_text(text)
    for flag, out in (("-o", "x.svg"), ("--html", "x.html")):
        code, err = cli("show", path, flag, tmp_path / out)
        assert code == 2, err
        assert not (tmp_path / out).exists()


@CORPUS
@given(how=st.sampled_from(["drop", "value", "kind"]), key=st.integers(0, 50), value=_odd_json())
def test_run_json_for_the_replay(tmp_path: Path, valid: dict[str, bytes], how: str, key: int, value: object) -> None:
    doc = json.loads(valid["run.json"])
    target = _paths(doc)[key % len(_paths(doc))]
    if how == "drop":
        _set(doc, target, None, delete=True)
    elif how == "value":
        _set(doc, target, value)
    else:
        doc["kind"] = value
    path = tmp_path / "run.json"
    path.write_text(json.dumps(doc))
    code, _ = cli("show", path, "--html", tmp_path / "x.html")
    assert (tmp_path / "x.html").exists() == (code == 0)
    (tmp_path / "x.html").unlink(missing_ok=True)


def test_inputs_that_are_not_regular_files_are_refused(tmp_path: Path, valid: dict[str, bytes]) -> None:
    import os

    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)  # a reader would block until a writer comes
    code, err = cli("show", fifo, "-o", tmp_path / "x.svg")
    assert code == 2 and "not a regular file" in err
    code, err = cli("show", tmp_path, "-o", tmp_path / "x.svg")
    assert code == 2 and "not a regular file" in err
    if Path("/dev/zero").exists():
        code, err = cli("show", "/dev/zero", "-o", tmp_path / "x.svg")
        assert code == 2 and "not a regular file" in err


def _lying_npz(path: Path) -> None:
    """An NPZ whose array headers claim 10^12 rows and whose members hold 64 bytes."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for k in ("perception", "motor", "pose"):
            header = io.BytesIO()
            np.lib.format.write_array_header_1_0(
                header, {"descr": "<f8", "fortran_order": False, "shape": (10**12, 16)}
            )
            z.writestr(f"{k}.npy", header.getvalue() + b"\0" * 64)
    path.write_bytes(buf.getvalue())


def test_lying_headers_and_non_regular_files_are_one_line(tmp_path: Path, valid: dict[str, bytes]) -> None:
    import os

    lie = tmp_path / "lie.npz"
    _lying_npz(lie)
    code, err = cli("train", "--log", lie, "-o", tmp_path / "m.psdm")
    assert code == 2 and "claims shape" in err
    for name in ("arena.toml", "log.csv", "log.npz", "model.psdm"):
        os.mkfifo(tmp_path / name)  # a reader would block until a writer came
    out = tmp_path / "o.psdm"
    for args in (
        ("train", tmp_path / "arena.toml"),
        ("train", "--log", tmp_path / "log.csv"),
        ("train", "--log", tmp_path / "log.npz"),
        ("train", "--log", "/dev/zero"),
    ):
        code, err = cli(*args, "-o", out)
        assert code == 2 and ("not a regular file" in err or "unknown log format" in err), (args, err)
    arena = tmp_path / "small.toml"
    arena.write_bytes(valid["small.toml"])
    nav = ("navigate", tmp_path / "model.psdm", arena, "--start", "0.8,0.8,0.8", "-o", tmp_path / "r.json")
    code, err = cli(*nav)
    assert code == 2 and "not a regular file" in err, err
    assert not out.exists() and not (tmp_path / "r.json").exists()


def test_a_csv_with_a_byte_order_mark_reads(tmp_path: Path, valid: dict[str, bytes]) -> None:
    plain, marked = tmp_path / "a.csv", tmp_path / "b.csv"
    plain.write_bytes(valid["up.csv"])
    marked.write_bytes(b"\xef\xbb\xbf" + valid["up.csv"])
    a, b = psdm.load_log(plain), psdm.load_log(marked)
    np.testing.assert_array_equal(a.perception, b.perception)
    np.testing.assert_array_equal(a.motor, b.motor)


def test_a_figure_with_a_coordinate_that_is_not_finite_is_refused(tmp_path: Path) -> None:
    import drawsvg as dw

    from psdm.render import save_svg

    d = dw.Drawing(10, 10)
    d.append(dw.Line(0, 0, float("inf"), 1))
    with pytest.raises(psdm.ParameterError, match="not finite"):
        save_svg(d, tmp_path / "x.svg")
    assert not (tmp_path / "x.svg").exists()
    # Through show: a results document whose success rate is 1e999 (JSON's infinity).
    out = tmp_path / "res"
    small = tmp_path / "small.toml"
    small.write_text(SMALL)
    args = ("eval", "--suite", "one-one", "--arena", small, "--trials", 1, "--methods", "nearest-neighbour")
    assert cli(*args, "--demos-per-route", 1, "-o", out)[0] == 0
    doc = json.loads((out / "results.json").read_text())
    doc["suites"][0]["results"][0]["success_rate"] = 1e308
    forged = tmp_path / "forged.json"
    forged.write_text(json.dumps(doc).replace("1e+308", "1e999"))
    code, err = cli("show", forged, "--chart", "-o", tmp_path / "chart.svg")
    assert code == 2 and "not finite" in err and not (tmp_path / "chart.svg").exists()
