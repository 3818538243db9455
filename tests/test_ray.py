"""The Ray executor (the [ray] extra): `psdm eval --executor ray` on a local Ray of
2 CPUs gives the results the local executor gives; a worker killed in the middle
of a run is retried by Ray and the results are unchanged."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import extra

extra("ray")
import psutil  # noqa: E402  (a dependency of ray)

ROOT = Path(__file__).resolve().parents[1]
WORK = ["--suite", "aliasing", "--methods", "self-organizing,predictive-h8-uniform,nearest-neighbour-ctx"]
WORK += ["--demos-per-route", "3", "--trials", "6", "--no-cache", "--quiet"]


def _eval(out: Path, *extra_args: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "psdm_cli", "eval", *WORK, "-o", str(out), *extra_args]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ))


def _strip(d):
    if isinstance(d, dict):
        return {k: _strip(v) for k, v in d.items() if "secs" not in k and k not in ("command", "cache", "executor")}
    if isinstance(d, list):
        return [_strip(x) for x in d]
    return d


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    p = _eval(out)
    _, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    return json.loads((out / "results.json").read_text())


def test_ray_gives_the_local_results(local, tmp_path):
    p = _eval(tmp_path, "--executor", "ray", "--jobs", "2")
    _, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    doc = json.loads((tmp_path / "results.json").read_text())
    assert (
        doc["executor"]["name"] == "ray" and doc["executor"]["tasks"] == 1 + 3 + 3 * 4
    )  # recording, trainings, batches
    assert _strip(doc) == _strip(local)


def test_a_killed_worker_is_retried_and_the_results_do_not_change(local, tmp_path):
    p = _eval(tmp_path, "--executor", "ray", "--jobs", "2")
    killed = None
    deadline = time.time() + 300
    while p.poll() is None and killed is None and time.time() < deadline:
        for proc in psutil.process_iter(["pid", "cmdline"]):
            line = " ".join(proc.info["cmdline"] or [])
            if "ray::train_task" in line or "ray::trial_task" in line:
                try:
                    os.kill(proc.info["pid"], signal.SIGKILL)
                    killed = line
                except ProcessLookupError:
                    continue
                break
        time.sleep(0.01)
    _, err = p.communicate(timeout=600)
    assert killed is not None, "no task was running to kill: the run finished first"
    assert p.returncode == 0, err
    doc = json.loads((tmp_path / "results.json").read_text())
    assert _strip(doc) == _strip(local)
