"""Training a laser robot (docs/results-laser.md, "Cost"): a TurtleBot3-like
body (the example lidar-homing arena's, driven at 10 Hz: dt 0.1 s) records its
routes with noise until it has N training pairs (18,000: 30 minutes of 10 Hz
driving), then `psdm train`'s default memory (predictive, history 8, one
location per pair) is fitted on them. All threads of the machine. Prints a
markdown table of the recording and the fit times against N and against the
scanner's beams (the perception stays 24 bins); never fails on time.

    .venv/bin/python benches/bench_laser.py [--pairs 4500,9000,18000] [--beams 120,240,360]
"""

from __future__ import annotations

import argparse
import time

import psdm
from psdm.experiments.training import training_error


def arena(beams: int) -> psdm.Arena:
    """lidar-homing at 10 Hz with a scanner of `beams` beams (24 bins)."""
    text = psdm.example_arena_path("lidar-homing").read_text()
    text = text.replace("beams = 360", f"beams = {beams}").replace("[robot]\n", "[robot]\ndt_secs = 0.1\n", 1)
    return psdm.Arena.from_toml(text, f"lidar-homing, {beams} beams, 10 Hz")


def demos_of(a: psdm.Arena, pairs: int) -> list[psdm.Demonstration]:
    out, n, seed = [], 0, 0
    while n < pairs:
        for r in a.route_names:
            d = a.record(r, noise=True, seed=seed)
            seed += 1
            if d.reached_goal:
                out.append(d)
                n += len(d)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pairs", default="4500,9000,18000")
    ap.add_argument("--beams", default="120,240,360")
    args = ap.parse_args()
    print("| beams | pairs N | recording (s) | fit (s) | training RMS |")
    print("|---|---|---|---|---|")
    rows = [(360, int(p)) for p in args.pairs.split(",")]
    rows += [(int(b), max(r[1] for r in rows)) for b in args.beams.split(",") if int(b) != 360]
    for beams, pairs in rows:
        a = arena(beams)
        t0 = time.perf_counter()
        demos = demos_of(a, pairs)
        rec = time.perf_counter() - t0
        n = sum(len(d) for d in demos)
        mem = psdm.PredictiveSDM(locations=n, input_dim=a.perception_dim, history=8, seed=0)
        t0 = time.perf_counter()
        nav = psdm.Navigator.fit(mem, demos)
        fit = time.perf_counter() - t0
        print(f"| {beams} | {n:,} | {rec:.1f} | {fit:.1f} | {training_error(nav, demos):.4f} |", flush=True)


if __name__ == "__main__":
    main()
