"""The aliasing suite's route-start trials for the self-organizing navigator at
several context lags and seeds (docs/history/results-2026-12-16.md, "The context lag with this protocol").

    .venv/bin/python scripts/context_lag_scan.py [--lags 0,16,24,32] [--seeds 0,1,2]

Each (lag, seed) is `psdm eval --suite aliasing --seed S --methods
self-organizing-ctx` with the protocol's `context_secs` set to the lag, and prints
the successes out of the trials.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import psdm
from psdm.experiments import PROTOCOL, run_suite
from psdm.experiments.suites import builtin_arena


def scan(lags: list[int], seeds: list[int]) -> dict[tuple[int, int], tuple[int, int]]:
    dt = psdm.Arena.load(builtin_arena("aliasing")).config["robot"]["dt_secs"]
    out = {}
    for seed in seeds:
        for lag in lags:
            # The suite's self-organizing-ctx method with its context lag replaced.
            protocol = replace(PROTOCOL, context_secs=lag * dt, methods=("self-organizing-ctx",))
            rows = run_suite("aliasing", seed=seed, protocol=protocol)["results"]
            ok, n = sum(r["successes"] for r in rows), sum(r["n"] for r in rows)
            out[(lag, seed)] = (ok, n)
            print(f"lag {lag:3d} steps  seed {seed}: {ok}/{n}", flush=True)
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lags", default="0,16,20,24,28,32,40")
    ap.add_argument("--seeds", default="0,1,2")
    a = ap.parse_args()
    scan([int(v) for v in a.lags.split(",")], [int(v) for v in a.seeds.split(",")])
