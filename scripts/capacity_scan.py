"""The aliasing suite's route-start trials for a few methods as the amount of
training data and the number of memory locations grow (docs/history/results-2026-12-16.md, "Data
and capacity").

    .venv/bin/python scripts/capacity_scan.py [--methods self-organizing-ctx,nearest-neighbour-ctx]
        [--demos 6,24] [--locations 1024,16384,pairs] [--epochs 1] [--seeds 0,1,2]

Each (demonstrations per route, locations, method, seed) is
`psdm eval --suite aliasing --seed S --methods M` with `demos_per_route`,
`locations` ("pairs": one per training pair) and `epochs` replaced; it prints the
successes out of the trials per seed and their mean. Method names are those of
`psdm info`'s suites (`psdm.experiments.METHODS`). Large memories are slow: 16384
locations with 24 demonstrations per route take about 30 s per method and seed
on 2 cores.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import psdm
from psdm.experiments import PROTOCOL, run_suite
from psdm.experiments.suites import builtin_arena
from psdm_cli.flags import eval_protocol


def successes(method_name: str, demos_per_route: int, locations: int | None, epochs: int, seed: int) -> int:
    """The method's successes in `psdm eval --suite aliasing --seed S` with the
    protocol's data size, memory size and passes replaced."""
    protocol = replace(
        PROTOCOL, demos_per_route=demos_per_route, locations=locations, epochs=epochs, methods=(method_name,)
    )
    record = run_suite("aliasing", seed=seed, protocol=protocol)
    return sum(row["successes"] for row in record["results"])


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--methods", default="self-organizing-ctx,nearest-neighbour-ctx")
    ap.add_argument("--demos", default="6,24")
    ap.add_argument("--locations", default="1024,16384")
    ap.add_argument("--epochs", type=int, default=PROTOCOL.epochs)
    ap.add_argument("--seeds", default="0,1,2")
    a = ap.parse_args()
    eval_protocol(methods=a.methods, demos_per_route=None, locations=None)  # unknown method names fail before any work
    seeds = [int(v) for v in a.seeds.split(",")]
    n = len(psdm.Arena.load(builtin_arena("aliasing")).route_names) * PROTOCOL.aliasing_trials_per_route
    location_counts = [None if v == "pairs" else int(v) for v in a.locations.split(",")]
    print("| method | demos per route | locations | " + " | ".join(f"seed {s}" for s in seeds) + " | mean |")
    print("|---|---|---|" + "---|" * (len(seeds) + 1))
    for d in (int(v) for v in a.demos.split(",")):
        for m in location_counts:
            for name in a.methods.split(","):
                lookup = name.startswith("nearest-neighbour")
                if lookup and m != location_counts[0]:
                    continue  # the lookup table has no locations: one row per data size
                out = [successes(name, d, m, a.epochs, s) for s in seeds]
                cells = " | ".join(f"{100 * k / n:.0f}%" for k in out)
                loc = "-" if lookup else ("one per pair" if m is None else str(m))
                print(f"| {name} | {d} | {loc} | {cells} | {100 * sum(out) / (n * len(out)):.0f}% |", flush=True)
