"""The aliasing suite's route-start trials for the self-organizing navigator at
several context lags and seeds (docs/results.md, "Context address: lag scan").

    .venv/bin/python scripts/context_lag_scan.py [--lags 0,16,24,32] [--seeds 0,1,2]

Each (lag, seed) records the demonstrations and draws the starts exactly as
`psdm eval --suite aliasing --seed S` does, and prints successes out of the trials.
"""

from __future__ import annotations

import argparse

import numpy as np

import psdm
from psdm.experiments import starts
from psdm.experiments.methods import Method, build_navigator
from psdm.experiments.protocol import PROTOCOL
from psdm.experiments.suites import builtin_arena, record_demos


def scan(lags: list[int], seeds: list[int]) -> dict[tuple[int, int], tuple[int, int]]:
    arena = psdm.Arena.load(builtin_arena("aliasing"))
    dt = arena.config["robot"]["dt_secs"]
    names = arena.route_names
    out = {}
    for seed in seeds:
        demos, _ = record_demos(arena, seed, PROTOCOL)
        rng = np.random.default_rng(seed)
        sets = [(r, starts.route_start(arena, r, PROTOCOL.aliasing_trials_per_route, rng, PROTOCOL)) for r in names]
        for lag in lags:
            method = Method(f"self-organizing-lag{lag}", "self-organizing", context_secs=lag * dt)
            nav = build_navigator(method, demos, seed=seed, dt_secs=dt)
            ok = n = 0
            for idx, (route, poses) in enumerate(sets):
                others = [o for o in names if o != route]
                res = psdm.run_trials(
                    arena, nav, poses, goal=route, other_goals=others, seeds=seed * 1_000_003 + 10_000 * idx
                )
                ok += sum(r.success for r in res)
                n += len(res)
            out[(lag, seed)] = (ok, n)
            print(f"lag {lag:3d} steps  seed {seed}: {ok}/{n}", flush=True)
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lags", default="0,16,20,24,28,32,40")
    ap.add_argument("--seeds", default="0,1,2")
    a = ap.parse_args()
    scan([int(v) for v in a.lags.split(",")], [int(v) for v in a.seeds.split(",")])
