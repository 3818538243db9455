"""What fails from anywhere and kidnapped, by where the robot starts (docs/results.md,
"From anywhere and kidnapped"): the aliasing suite's told start sets (the same
starts, recordings, training and noise seeds as `psdm eval`), run for one method,
and each trial counted by the distance from its start (a kidnapped trial's: where
it is carried to) to the nearest edge of another goal, which ends the trial as a
wrong goal when entered. The `anywhere` starts keep 2 m from the goal they are
told, not from the others: some begin inside another goal or a step from it.

    .venv/bin/python scripts/rival_goal_starts.py [--suite aliasing] [--seeds 0-4]
        [--method predictive-h8-uniform-graph]

Prints one markdown table per start set, and every failure (seed, route,
outcome, distance, steps) before it.
"""

from __future__ import annotations

import argparse
import math

import psdm
from psdm.experiments.methods import OPT_IN, methods_for
from psdm.experiments.protocol import PROTOCOL
from psdm.experiments.suites import aliasing_start_sets, batch_seed, builtin_arena, run_start_set, train_one
from psdm.experiments.training import record_demos
from psdm_cli.flags import parse_seeds

#: The distance bands (m from another goal's edge; "inside": at or below 0).
BANDS = ((0.0, "inside another goal"), (0.1, "within 0.1 m of its edge"), (0.3, "0.1-0.3 m"), (1.0, "0.3-1 m"))


def band(edge: float) -> str:
    return next((name for top, name in BANDS if edge <= top), "farther than 1 m")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="aliasing", choices=("aliasing", "branching"))
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--method", default="predictive-h8-uniform-graph")
    a = ap.parse_args()
    methods = {m.name: m for m in OPT_IN + methods_for(PROTOCOL)}
    if a.method not in methods or not methods[a.method].describe()["told_goal"]:
        raise SystemExit(f"--method {a.method!r}: expected a method told the goal")
    arena = psdm.Arena.load(builtin_arena(a.suite))
    counts: dict[tuple[str, str], list[int]] = {}
    for seed in parse_seeds(a.seeds):
        demos, _ = record_demos(arena, seed, PROTOCOL)
        nav, _ = train_one(arena, demos, methods[a.method], seed, PROTOCOL)
        sets = aliasing_start_sets(arena, n=PROTOCOL.aliasing_trials_per_route, seed=seed, p=PROTOCOL, told=True)
        for i, s in enumerate(sets):
            if not s.told_only:
                continue
            rivals = [arena.goal_region(g) for g in s.others]
            res = run_start_set(arena, nav, s, batch_seed(seed, i))
            where = s.poses if s.kidnaps is None else s.kidnaps[:, 1:]
            for q, r in zip(where, res, strict=True):
                edge = min(math.hypot(q[0] - g[0], q[1] - g[1]) - g[2] for g in rivals)
                c = counts.setdefault((s.name, band(edge)), [0, 0])
                c[0] += 1
                if not r.success:
                    c[1] += 1
                    ended = f"{r.outcome} {r.reached or ''}".strip()
                    print(f"seed {seed} {s.name} {s.route}: {ended}, {edge:.2f} m from another goal, {r.steps} steps")
    for name in ("anywhere", "kidnapped"):
        print(f"\n| {name}: start | trials | failed |\n|---|---|---|")
        for b in [n for _, n in BANDS] + ["farther than 1 m"]:
            n, f = counts.get((name, b), [0, 0])
            print(f"| {b} | {n} | {f} ({100 * f / max(n, 1):.0f}%) |")


if __name__ == "__main__":
    main()
