"""What training needs, shared by the suites and the command line: the teacher's
recordings of an arena's routes, a navigator's open-loop training error, and an
arena as a results document records it."""

from __future__ import annotations

import hashlib
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import psdm
from psdm.atomic import read_regular_file
from psdm.experiments.protocol import Protocol
from psdm.experiments.seeds import derive_seed


def arena_text(path: str | os.PathLike[str]) -> str:
    """An arena file's text, read as `psdm.Arena.load` reads it: a regular file of
    at most MAX_ARENA_BYTES, on a thread of its own (Ctrl-C answers on a stalled
    mount)."""
    p = Path(path)
    return read_regular_file(p, psdm._psdm.MAX_ARENA_BYTES, "an arena", psdm.ArenaError).decode("utf-8")


def arena_info(text: str, source: str) -> dict[str, Any]:
    """An arena as a results document records it: where it came from, its hash, its text."""
    return {"source": source, "sha256": hashlib.sha256(text.encode()).hexdigest(), "toml": text}


#: A recording that does not reach its goal (the wander pushed the robot into a wall)
#: is discarded and driven again with the next seed, at most this many times.
MAX_RECORDING_TRIES = 10


def record_demos(
    arena: psdm.Arena, seed: int, p: Protocol, routes: Sequence[str] | None = None
) -> tuple[list[psdm.Demonstration], int]:
    """Every route (or those named), `demos_per_route` times, with noise (seeded per
    route and repeat). Returns the demonstrations and how many failed recordings
    were discarded."""
    demos, discarded = [], 0
    for i, route in enumerate(arena.route_names):
        if routes is not None and route not in routes:
            continue
        for k in range(p.demos_per_route):
            for attempt in range(MAX_RECORDING_TRIES):
                d = arena.record(route, noise=True, seed=derive_seed(seed, "recording", i, k, attempt))
                if d.reached_goal:
                    demos.append(d)
                    break
                discarded += 1
            else:
                raise psdm.ParameterError(
                    f"route '{route}': the teacher did not reach its goal in {MAX_RECORDING_TRIES} noisy recordings"
                )
    return demos, discarded


def training_error(nav: psdm.Navigator, demos: Sequence[psdm.Demonstration]) -> float:
    """RMS over all steps and motor components of the navigator's open-loop output
    (every demonstration from an empty history; in parallel)."""
    # A navigator told the goal is told where each demonstration ended.
    goals = [(*d.pose[-1, :2], 1e-3) for d in demos] if nav.destination in ("goal", "graph") else None
    outs = nav.predict_many([d.perception for d in demos], goals=goals)
    err = sum(float(np.sum((out - d.motor) ** 2)) for out, d in zip(outs, demos, strict=True))
    count = sum(out.size for out in outs)
    return float(np.sqrt(err / count))
