"""Shared fixtures: seeded random demonstrations."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import pytest

# The tests train afresh: no navigator from the user's cache (a test of the cache
# passes --cache DIR).
os.environ.setdefault("PSDM_CACHE", "off")


def random_demo(rng: np.random.Generator, T: int, n: int, k: int):
    """A smooth random walk in perception space with motors that depend on it."""
    P = np.cumsum(rng.normal(scale=0.3, size=(T, n)), axis=0)
    M = np.tanh(P[:, :k] + rng.normal(scale=0.1, size=(T, k)))
    return P, M


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def laser_run(tmp_path, memory: list[str], max_steps: int, outputs: list[str]) -> tuple[Any, dict[str, Any]]:
    """A laser robot from the command line: `psdm train` on lidar-homing (300
    locations, one demonstration per route, the `memory` flags), then `psdm
    navigate` from route east's start for `max_steps` steps, seed 2, writing
    run.json and the `outputs` flags' files. The arena and run.json's trajectory."""
    import json

    from typer.testing import CliRunner

    import psdm
    from psdm_cli.main import app

    lidar = str(psdm.example_arena_path("lidar-homing"))
    runner = CliRunner()
    model = tmp_path / "m.psdm"
    train = ["train", lidar, "-o", str(model), *memory, "--locations", "300", "--demos-per-route", "1", "--quiet"]
    r = runner.invoke(app, train)
    assert r.exit_code == 0, r.output
    arena = psdm.Arena.load(lidar)
    x, y, h = arena.start_pose("east")
    args = ["navigate", str(model), lidar, "--start", f"{x},{y},{h}", "--max-steps", str(max_steps), "--seed", "2"]
    r = runner.invoke(app, [*args, "-o", str(tmp_path / "run.json"), *outputs, "--quiet"])
    assert r.exit_code == 0, r.output
    return arena, json.loads((tmp_path / "run.json").read_text())["trajectory"]


def extra(module: str):
    """Imports an optional extra's module (predictive-sdm[gym], [ros], [rerun], [sklearn]).
    Without it the test is skipped, unless PSDM_EXTRAS=required (the Makefile's
    test target and CI set it), where a missing extra is a failure."""
    import importlib
    import os

    if os.environ.get("PSDM_EXTRAS") == "required":
        return importlib.import_module(module)
    return pytest.importorskip(module)
