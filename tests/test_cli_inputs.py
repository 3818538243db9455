"""Command-line arguments out of range end with one `psdm: error:` line and exit
status 2, before any work and with no output file; JSON outputs are strict."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

import psdm
from psdm.jsonout import dumps

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "data" / "small.toml"


def run(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "psdm_cli", *map(str, args)], capture_output=True, text=True, check=False
    )


def one_line(r: subprocess.CompletedProcess[str], needle: str) -> None:
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("psdm: error:") and needle in lines[0], r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("seed", [-1, 2**32, 2**63])
def test_seeds_out_of_range(tmp_path, seed):
    out = tmp_path / "out"
    one_line(run("record", SMALL, "--route", "up", "-o", out.with_suffix(".csv"), "--seed", seed), "--seed")
    one_line(run("train", SMALL, "-o", out.with_suffix(".psdm"), "--seed", seed), "--seed")
    one_line(run("eval", "--suite", "aliasing", "--arena", SMALL, "-o", out, "--seed", seed), "--seed")
    if seed >= 0:  # --seeds takes the range --seed takes, and names the seed out of it
        one_line(
            run("eval", "--suite", "aliasing", "--arena", SMALL, "-o", out, "--seeds", f"0,{seed}"), f"seed {seed}"
        )
    model = tmp_path / "m.psdm"
    r = run("train", SMALL, "-o", model, "--memory", "self-organizing", "--locations", "32", "--demos-per-route", "1")
    assert r.returncode == 0, r.stderr
    start = "0.8,0.8,0.8"
    one_line(run("navigate", model, SMALL, "--start", start, "-o", out.with_suffix(".json"), "--seed", seed), "--seed")
    assert not list(tmp_path.glob("out*"))


def test_max_steps_below_one(tmp_path):
    model = tmp_path / "m.psdm"
    r = run("train", SMALL, "-o", model, "--memory", "self-organizing", "--locations", "32", "--demos-per-route", "1")
    assert r.returncode == 0, r.stderr
    out = tmp_path / "run.json"
    for steps in (0, -5):
        r = run("navigate", model, SMALL, "--start", "0.8,0.8,0.8", "-o", out, "--max-steps", steps)
        one_line(r, "--max-steps")
    assert not out.exists()


def test_json_outputs_refuse_nan():
    assert json.loads(dumps({"a": [1.5, None]}, "x")) == {"a": [1.5, None]}
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(psdm.NonFiniteError, match="run.json: holds NaN or infinity"):
            dumps({"poses": [[0.0, bad, 1.0]]}, "run.json")


def test_bad_logs_are_log_errors(tmp_path):
    binary = tmp_path / "x.csv"
    binary.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(psdm.LogError, match="not a text CSV"):
        psdm.load_log(binary)
    notzip = tmp_path / "x.npz"
    notzip.write_bytes(b"PK\x03\x04 this is not a zip archive at all")
    with pytest.raises(psdm.LogError, match="not a readable NPZ"):
        psdm.load_log(notzip)
    for p in (binary, notzip):
        one_line(run("train", "--log", p, "-o", tmp_path / "m.psdm"), str(p))
    assert not (tmp_path / "m.psdm").exists()


@pytest.mark.parametrize(
    "text",
    ["[]", "null", "3", '{"kind": "run"}', '{"kind": "run", "arena": 1}', '{"suites": []}', '{"suites": [{"x": 1}]}'],
)
def test_show_refuses_what_it_cannot_draw(tmp_path, text):
    src = tmp_path / "doc.json"
    src.write_text(text)
    out = tmp_path / "fig.svg"
    r = run("show", src, "-o", out)
    assert r.returncode == 2 and r.stderr.startswith("psdm: error:") and "Traceback" not in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert "--suite None" not in r.stderr  # the option was not given
    assert not out.exists()


def test_show_refuses_a_model_file(tmp_path):
    model = tmp_path / "m.psdm"
    r = run("train", SMALL, "-o", model, "--memory", "self-organizing", "--locations", "32", "--demos-per-route", "1")
    assert r.returncode == 0, r.stderr
    one_line(run("show", model, "-o", tmp_path / "fig.svg"), "not JSON")


def test_outputs_are_checked_before_any_work(tmp_path):
    model = tmp_path / "m.psdm"
    r = run("train", SMALL, "-o", model, "--memory", "self-organizing", "--locations", "32", "--demos-per-route", "1")
    assert r.returncode == 0, r.stderr
    ok = tmp_path / "ok.json"
    r = run("navigate", model, SMALL, "--start", "0.8,0.8,0.8", "-o", ok, "--svg", tmp_path / "nowhere" / "run.svg")
    one_line(r, "nowhere")
    assert not ok.exists()
    a_file = tmp_path / "file"
    a_file.write_text("x")
    one_line(run("eval", "--suite", "aliasing", "--arena", SMALL, "-o", a_file, "--trials", "1"), "not a directory")


def test_a_corrupted_model_file_is_refused(tmp_path):
    model = tmp_path / "m.psdm"
    r = run("train", SMALL, "-o", model, "--memory", "self-organizing", "--locations", "32", "--demos-per-route", "1")
    assert r.returncode == 0, r.stderr
    data = bytearray(model.read_bytes())
    start = 8 + int.from_bytes(data[:8], "little")  # after the safetensors header
    data[start + 100] ^= 0x20
    bad = tmp_path / "bad.psdm"
    bad.write_bytes(bytes(data))
    with pytest.raises(psdm.ModelFileError, match="checksum mismatch"):
        psdm.Navigator.load(bad)
    with pytest.raises(psdm.ModelFileError, match="checksum mismatch"):
        psdm.load(bad)
    out = tmp_path / "run.json"
    one_line(run("navigate", bad, SMALL, "--start", "0.8,0.8,0.8", "-o", out), "checksum mismatch")
    assert not out.exists()


def test_jobs_are_bounded(tmp_path):
    import os

    most = 4 * (os.cpu_count() or 1)
    for jobs in (0, most + 1, 10000):
        r = run("eval", "--suite", "aliasing", "--arena", SMALL, "-o", tmp_path / "res", "--jobs", jobs)
        one_line(r, "--jobs")
    assert not (tmp_path / "res").exists()


def test_an_arena_too_large_for_spl_is_refused_before_any_work(tmp_path):
    """Issue 13 item 1: a 10 km arena ended in numpy's MemoryError after all the training."""
    text = SMALL.read_text()
    size = next(line for line in text.splitlines() if line.startswith("size ="))
    big = tmp_path / "big.toml"
    big.write_text(text.replace(size, "size = [10000.0, 10000.0]"))
    out = tmp_path / "out"
    r = run("eval", "--suite", "aliasing", "--arena", big, "-o", out, "--trials", 1)
    one_line(r, "too large for the suites' SPL")
    assert not out.exists()


def test_ctrl_c_ends_a_many_threaded_eval_at_once(tmp_path):
    """Issue 13 item 2: Ctrl-C ends any command within about a second, with exit
    status 130, one line, and nothing written; at the largest --jobs too."""
    import signal
    import time

    out = tmp_path / "out"
    jobs = psdm.parallel.max_threads()
    p = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "psdm_cli",
            "eval",
            "--suite",
            "aliasing",
            "-o",
            str(out),
            "--jobs",
            str(jobs),
            "--quiet",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),  # a shell's background jobs ignore it
    )
    time.sleep(4.0)  # inside the recording or the first training
    assert p.poll() is None, "the eval ended before the interrupt"
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=30)[1]
    took = time.perf_counter() - t0
    assert p.returncode == 130, err
    assert err.strip() == "psdm: interrupted"
    assert took < 5.0, f"took {took:.1f} s to stop"
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize("delay", [0.05, 0.2, 0.4])
def test_ctrl_c_while_psdm_starts_is_one_line(delay):
    """Ctrl-C during the imports (numpy, the extension, Typer): the same line and
    status as later, not a KeyboardInterrupt traceback (exit -2)."""
    import signal
    import time

    p = subprocess.Popen(
        [sys.executable, "-m", "psdm_cli", "info"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    time.sleep(delay)
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=30)[1]
    if p.returncode == 0:
        return  # `info` finished before the signal came
    if "Traceback" in err and "psdm" not in err:
        return  # the signal came inside the interpreter's own start-up (runpy), before any psdm code
    assert "Traceback" not in err, err
    assert p.returncode in (130, -signal.SIGINT) and (err.strip() in ("psdm: interrupted", "")), (p.returncode, err)


@pytest.mark.parametrize(
    "args",
    [
        ("eval", "--trials", "1000000000"),
        ("eval", "--seeds", "0-100000"),
        ("eval", "--seeds", "0-4294967295"),
        ("eval", "--epochs", "1000000000"),
        ("train", str(SMALL), "--epochs", "1000000000"),
        ("train", str(SMALL), "--locations", "999999999"),
    ],
)
def test_runs_are_bounded_before_any_work(tmp_path, args):
    out = tmp_path / ("out" if args[0] == "eval" else "m.psdm")
    r = run(*args, "-o", out)
    one_line(r, "--")
    assert "limit of one run" in r.stderr or "at most 1,000,000" in r.stderr
    assert not out.exists()


def test_no_limits_lifts_a_bound(tmp_path):
    args = ("train", SMALL, "--memory", "self-organizing", "--locations", "16", "--demos-per-route", "1")
    one_line(run(*args, "--epochs", "1001", "-o", tmp_path / "a.psdm"), "--epochs 1001")
    r = run(*args, "--epochs", "1001", "--no-limits", "--quiet", "-o", tmp_path / "b.psdm")
    assert r.returncode == 0, r.stderr


def test_the_teachers_options_without_an_arena_are_bad_input(tmp_path):
    log = tmp_path / "up.csv"
    assert run("record", SMALL, "--route", "up", "-o", log, "--quiet").returncode == 0
    for extra in (("--routes", "nope"), ("--demos-per-route", "3")):
        one_line(run("train", "--log", log, *extra, "-o", tmp_path / "m.psdm"), f"{extra[0]} goes with an ARENA")
    assert not (tmp_path / "m.psdm").exists()
