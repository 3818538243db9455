"""Outputs never overwrite inputs or each other, are written through symbolic
links, and a command that fails leaves none of its outputs behind (eval: results
come last, and what it wrote is removed if they cannot be)."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

import psdm
import psdm.experiments.report as report
from psdm.atomic import write_atomic

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "data" / "small.toml"


def run(*args: object, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "psdm_cli", *map(str, args)], capture_output=True, text=True, check=False, cwd=cwd
    )


def one_line(r: subprocess.CompletedProcess[str], needle: str) -> None:
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("psdm: error:") and needle in lines[0], r.stderr
    assert "Traceback" not in r.stderr


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    d = tmp_path_factory.mktemp("outputs")
    r = run("train", SMALL, "-o", d / "m.psdm", "--locations", "60", "--demos-per-route", "1", "--quiet")
    assert r.returncode == 0, r.stderr
    r = run(
        "navigate", d / "m.psdm", SMALL, "--start", "1,1,0", "--goal", "up", "--max-steps", "20", "-o", d / "run.json"
    )
    assert r.returncode == 0, r.stderr
    return d


def test_an_output_that_is_an_input_is_refused(made, tmp_path):
    run_json = made / "run.json"
    before = run_json.read_bytes()
    one_line(run("show", run_json, "-o", run_json), "is the input")
    link = tmp_path / "alias.json"
    link.symlink_to(run_json)
    one_line(run("show", run_json, "--html", link), "is the input")
    one_line(run("train", SMALL, "-o", SMALL), "is the input")
    one_line(
        run(
            "record",
            SMALL,
            "--route",
            "up",
            "-o",
            tmp_path / ".." / tmp_path.name / "x.csv",
            "--bag",
            tmp_path / "x.csv",
        ),
        "is also",
    )
    nav = ("navigate", made / "m.psdm", SMALL, "--start", "1,1,0", "--goal", "up")
    one_line(run(*nav, "-o", made / "m.psdm"), "is the input")
    assert run_json.read_bytes() == before and SMALL.exists()


def test_two_outputs_on_one_path_are_refused(made, tmp_path):
    x = tmp_path / "x.svg"
    one_line(run("show", made / "run.json", "-o", x, "--html", x), "is also")
    nav = ("navigate", made / "m.psdm", SMALL, "--start", "1,1,0", "--goal", "up")
    one_line(run(*nav, "-o", tmp_path / "r.json", "--svg", tmp_path / "r.json"), "is also")
    assert not list(tmp_path.iterdir())


def test_an_output_through_a_symlink_replaces_the_file_not_the_link(made, tmp_path):
    real = tmp_path / "real.svg"
    real.write_text("old")
    link = tmp_path / "link.svg"
    link.symlink_to(real)
    r = run("show", made / "run.json", "-o", link, "--quiet")
    assert r.returncode == 0, r.stderr
    assert link.is_symlink() and real.read_text().startswith("<?xml")
    # The model file's writer (Rust) too.
    mlink = tmp_path / "model-link.psdm"
    mreal = tmp_path / "model.psdm"
    mreal.write_bytes(b"old")
    mlink.symlink_to(mreal)
    psdm.Navigator.load(made / "m.psdm").save(mlink)
    assert mlink.is_symlink() and psdm.Navigator.load(mreal).memory is not None


def test_a_failing_second_output_leaves_no_first_one(made, tmp_path):
    # --html into a directory that does not exist fails after the SVG was written.
    svg = tmp_path / "fig.svg"
    r = run("show", made / "run.json", "-o", svg, "--html", tmp_path / "missing" / "replay.html")
    assert r.returncode != 0 and "Traceback" not in r.stderr
    assert not svg.exists()


def test_a_failure_removes_what_it_overwrote_and_keeps_what_it_did_not_reach(made, tmp_path):
    old = tmp_path / "old.svg"
    old.write_text("a figure of an earlier run")
    r = run("show", made / "run.json", "-o", old, "--html", tmp_path / "missing" / "replay.html")
    assert r.returncode != 0 and not old.exists()  # overwritten by this run, then removed
    kept = tmp_path / "kept.html"
    kept.write_text("a replay of an earlier run")
    r = run("show", made / "run.json", "-o", tmp_path / "missing" / "fig.svg", "--html", kept)
    assert r.returncode != 0 and kept.read_text() == "a replay of an earlier run"


def test_threads_saving_one_path_do_not_collide(made, tmp_path):
    nav = psdm.Navigator.load(made / "m.psdm")
    target, errors = tmp_path / "same.psdm", []

    def save() -> None:
        try:
            for _ in range(20):
                nav.save(target)
        except Exception as e:  # noqa: BLE001 - the test reports any failure
            errors.append(e)

    threads = [threading.Thread(target=save) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == [] and psdm.Navigator.load(target).memory is not None
    assert [p.name for p in tmp_path.iterdir()] == ["same.psdm"]


def test_eval_writes_results_last_and_removes_its_figures_if_they_fail(tmp_path, monkeypatch):
    doc_dir = tmp_path / "out"
    calls = []
    real = report.write_atomic

    def failing(path, data):  # the results document cannot be written (a full disk)
        calls.append(Path(path).name)
        if Path(path).name == "results.json":
            raise OSError(28, "No space left on device", str(path))
        real(path, data)

    doc = report.results_document([psdm.experiments.run_suite("one-one", arena=SMALL, trials=1)], command="test")
    monkeypatch.setattr(report, "write_atomic", failing)
    with pytest.raises(OSError):
        report.write_results(doc, doc_dir)
    assert calls[-1] == "results.json" and "summary.md" in calls
    assert list(doc_dir.iterdir()) == []


def test_write_atomic_names_the_users_path(tmp_path):
    with pytest.raises(OSError) as e:
        write_atomic(tmp_path / "no" / "such" / "x.svg", b"x")
    assert str(tmp_path / "no" / "such" / "x.svg") in str(e.value)
    assert os.listdir(tmp_path) == []
