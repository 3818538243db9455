"""A suite's success per method over several seeds (docs/results.md, "Over seeds").

    .venv/bin/python scripts/seed_spread.py [--suite aliasing] [--seeds 0,1,2,3,4]
        [--methods A,B] [--trials N] [--arena FILE] [--save DIR]

Each seed is `psdm eval --suite SUITE --seed S` in full: its own demonstrations,
its own memories' initialisation, its own starts and noise. Prints one markdown
table: the success rate per method and start set (and shared length, for the
sweep) for each seed, the pooled rate over the seeds (every seed has the same
number of trials) and the worst seed. `--save DIR` keeps each seed's record as
DIR/SUITE-seedS.json.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path
from typing import Any

from psdm.experiments import PROTOCOL, SUITES, run_suite

Key = tuple[str, str, float | None]


def spread(suite: str, seeds: list[int], save: Path | None = None, **kw: Any) -> dict[Key, list[tuple[int, int]]]:
    counts: dict[Key, list[tuple[int, int]]] = {}
    for seed in seeds:
        record = run_suite(suite, seed=seed, **kw)
        if save is not None:
            save.mkdir(parents=True, exist_ok=True)
            (save / f"{suite}-seed{seed}.json").write_text(json.dumps(record))
        for row in record["results"]:
            key = (row["method"], row["start_set"], row.get("shared_length_m"))
            counts.setdefault(key, []).append((row["successes"], row["n"]))
    return counts


def table(counts: dict[Key, list[tuple[int, int]]], seeds: list[int]) -> str:
    sweep = any(k[2] is not None for k in counts)
    head = "| method | start set |" + (" L (m) |" if sweep else "")
    head += "".join(f" seed {s} |" for s in seeds) + " pooled | worst |"
    lines = [head, "|---|---|" + ("---|" if sweep else "") + "---|" * (len(seeds) + 2)]
    for (method, start_set, length), v in counts.items():
        cells = "".join(f" {100 * s / n:.0f}% |" for s, n in v)
        s, n = sum(c[0] for c in v), sum(c[1] for c in v)
        worst = min(c[0] / c[1] for c in v)
        lead = f"| {method} | {start_set} |" + (f" {length:g} |" if sweep else "")
        lines.append(f"{lead}{cells} {100 * s / n:.1f}% | {100 * worst:.0f}% |")
    return "\n".join(lines)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suite", default="aliasing", choices=list(SUITES))
    ap.add_argument("--seeds", default="0,1,2,3,4")
    ap.add_argument("--methods", default=None, help="comma-separated method names (default: all)")
    ap.add_argument("--trials", type=int, default=None)
    ap.add_argument("--arena", type=Path, default=None)
    ap.add_argument("--save", type=Path, default=None)
    a = ap.parse_args()
    seeds = [int(v) for v in a.seeds.split(",")]
    protocol = replace(PROTOCOL, methods=tuple(a.methods.split(","))) if a.methods else PROTOCOL
    kw: dict[str, Any] = {"protocol": protocol, "trials": a.trials}
    if a.arena is not None:
        kw["arena"] = a.arena
    print(table(spread(a.suite, seeds, a.save, **kw), seeds))
