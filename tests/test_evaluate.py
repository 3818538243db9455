"""psdm.experiments.evaluate: the library call behind `psdm eval`, from Python
without the command line."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import jsonschema
import pytest

import psdm
from psdm.experiments import PROTOCOL, evaluate
from psdm.experiments.cache import NavigatorCache
from psdm.experiments.report import write_results

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "data" / "small.toml"
METHODS = ("self-organizing", "nearest-neighbour")
FAST = dataclasses.replace(PROTOCOL, methods=METHODS, demos_per_route=2)


def _strip(d: Any) -> Any:
    """Without what differs from run to run or between the two callers: timings,
    the command, the cache's record and the figures (the CLI writes them)."""
    if isinstance(d, dict):
        return {k: _strip(v) for k, v in d.items() if "secs" not in k and k not in ("command", "cache", "figures")}
    if isinstance(d, list):
        return [_strip(x) for x in d]
    return d


class Recorder:
    """A progress bar that keeps what it was told."""

    def __init__(self) -> None:
        self.tasks: list[list[Any]] = []

    def add_task(self, description: str, /, *, total: int) -> int:
        self.tasks.append([description, total, 0])
        return len(self.tasks) - 1

    def update(self, task: int, /, *, advance: int = 0, description: str | None = None) -> None:
        self.tasks[task][2] += advance


def test_evaluate_gives_the_document_psdm_eval_writes(tmp_path):
    bar = Recorder()
    doc = evaluate(["aliasing"], arenas=[SMALL], seeds=[0, 1], trials=3, protocol=FAST, progress=bar)
    jsonschema.validate(doc | {"figures": []}, psdm.results_schema())
    assert [(s["suite"], s["seed"]) for s in doc["suites"]] == [("aliasing", 0), ("aliasing", 1)]
    assert doc["executor"] == {"name": "local"} and doc["cache"] is None
    assert doc["command"].startswith("psdm.experiments.evaluate(['aliasing']")
    assert bar.tasks == [["aliasing", bar.tasks[0][1], bar.tasks[0][1]]] and bar.tasks[0][1] > 0
    args = ["eval", "--suite", "aliasing", "--arena", SMALL, "--seeds", "0-1", "--trials", "3"]
    args += ["--methods", ",".join(METHODS), "--demos-per-route", "2", "--no-cache", "-o", tmp_path / "cli", "-q"]
    subprocess.run([sys.executable, "-m", "psdm_cli", *map(str, args)], check=True)
    cli = json.loads((tmp_path / "cli" / "results.json").read_text())
    assert _strip(json.loads(json.dumps(doc))) == _strip(cli)  # tuples become lists in JSON
    # write_results adds the figures, as the CLI's.
    names = write_results(doc, tmp_path / "lib")
    assert names == cli["figures"]


def test_the_cache_is_an_argument(tmp_path):
    cache = NavigatorCache(tmp_path / "cache")
    first = evaluate(["one-one"], arenas=[SMALL], trials=1, protocol=FAST, cache=cache)
    again = evaluate(["one-one"], arenas=[SMALL], trials=1, protocol=FAST, cache=NavigatorCache(tmp_path / "cache"))
    assert first["cache"]["misses"] == len(METHODS) and first["cache"]["hits"] == 0
    assert again["cache"]["hits"] == len(METHODS) and again["cache"]["misses"] == 0
    assert _strip(first) == _strip(again)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"suites": ["nope"]}, "expected some of"),
        ({"suites": []}, "expected some of"),
        ({"seeds": []}, "at least one seed"),
        ({"seeds": [-1]}, "seed -1"),
        ({"seeds": [2**32]}, "seed 4294967296"),
        ({"trials": 0}, "trials = 0"),
    ],
)
def test_bad_arguments_are_one_clear_error_before_any_work(kwargs, message):
    args = {"suites": ["aliasing"], "arenas": [SMALL], "protocol": FAST} | kwargs
    with pytest.raises(psdm.ParameterError, match=message):
        evaluate(**args)


def test_a_missing_arena_is_named():
    with pytest.raises((psdm.ArenaError, FileNotFoundError, psdm.ParameterError), match="nowhere.toml"):
        evaluate(["aliasing"], arenas=[ROOT / "nowhere.toml"], protocol=FAST)
