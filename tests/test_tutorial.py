"""docs/tutorial.md runs as pasted: its Python blocks in order, in one namespace,
in an empty directory (scripts/run_tutorial.py), and writes what it says."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import jsonschema

import psdm

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("run_tutorial", ROOT / "scripts" / "run_tutorial.py")
assert spec is not None and spec.loader is not None
run_tutorial = importlib.util.module_from_spec(spec)
spec.loader.exec_module(run_tutorial)


def test_the_tutorial_runs_and_writes_what_it_shows(tmp_path):
    assert len(run_tutorial.blocks()) == 6
    ns = run_tutorial.run_blocks(tmp_path)
    # Section 4: the navigator told the goal takes B's branch from B's start.
    assert ns["runs"]["told the goal"].outcome == "success"
    assert ns["runs"]["told the goal"].reached == "B"
    # Section 5: a results document psdm show and the schema accept, with its figures.
    doc = json.loads((tmp_path / "results" / "results.json").read_text())
    jsonschema.validate(doc, psdm.results_schema())
    assert {r["method"] for r in doc["suites"][0]["results"]} == set(ns["methods"])
    for made, shown in run_tutorial.SHOWN.items():
        assert (tmp_path / made).stat().st_size > 0
        assert (ROOT / "docs" / "figures" / shown).is_file(), f"docs/figures/{shown}: run scripts/run_tutorial.py"
        assert f"figures/{shown}" in run_tutorial.TUTORIAL.read_text()
    # Section 6: the replay page, with what the navigator recalled.
    page = (tmp_path / "tutorial-replay.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and '"recall":{' in page
    assert psdm.Navigator.load(tmp_path / "told.psdm").destination == "goal"
