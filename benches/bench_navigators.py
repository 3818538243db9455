"""The navigation step of every method of the suites, one thread: each method is
trained as the aliasing suite trains it (example arena, seed 0, the protocol's
demonstrations and one location per training pair), then `Navigator.predict`
drives it open loop over every training perception (a native loop: the step
itself, no Python per step). Prints a markdown table; never fails on time.

    .venv/bin/python benches/bench_navigators.py
"""

from __future__ import annotations

import time

import numpy as np

import psdm
from psdm.experiments import PROTOCOL
from psdm.experiments.methods import build_navigator, methods_for
from psdm.experiments.suites import builtin_arena
from psdm.experiments.training import record_demos


def main() -> None:
    arena = psdm.Arena.load(builtin_arena("aliasing"))
    demos, _ = record_demos(arena, 0, PROTOCOL)
    dt = arena.config["robot"]["dt_secs"]
    P = np.concatenate([d.perception for d in demos])
    print(f"aliasing arena, {len(demos)} demonstrations, {len(P)} training pairs; {len(P)} steps timed per method\n")
    print("| method | train (s) | per step (ms) |")
    print("|---|---|---|")
    for m in methods_for(PROTOCOL):
        t0 = time.perf_counter()
        nav = build_navigator(m, demos, seed=0, dt_secs=dt)
        train = time.perf_counter() - t0
        goal = arena.goal(arena.route_names[0]) if nav.destination == "goal" else None
        nav.predict(P[:50], goal=goal)  # warm up
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            nav.predict(P, goal=goal)
            best = min(best, time.perf_counter() - t0)
        print(f"| {m.name} | {train:.1f} | {1000 * best / len(P):.3f} |", flush=True)


if __name__ == "__main__":
    with psdm.threads(1):
        main()
