"""A suite's success per method over several seeds (docs/results.md, "Over seeds").

    .venv/bin/python scripts/seed_spread.py [--suite aliasing] [--seeds 0,1,2,3,4]

Each seed is `psdm eval --suite SUITE --seed S` in full: its own demonstrations,
its own memories' initialisation, its own starts and noise. Prints one markdown
table: the success rate per method and start set for each seed, and the mean
over the seeds (every seed has the same number of trials).
"""

from __future__ import annotations

import argparse

from psdm.experiments import run_suite


def spread(suite: str, seeds: list[int]) -> dict[tuple[str, str], list[float]]:
    rates: dict[tuple[str, str], list[float]] = {}
    for seed in seeds:
        record = run_suite(suite, seed=seed)
        for row in record["results"]:
            rates.setdefault((row["method"], row["start_set"]), []).append(row["success_rate"])
    return rates


def table(rates: dict[tuple[str, str], list[float]], seeds: list[int]) -> str:
    head = "| method | start set | " + " | ".join(f"seed {s}" for s in seeds) + " | mean |"
    rule = "|---|---|" + "---|" * (len(seeds) + 1)
    lines = [head, rule]
    for (method, start_set), v in rates.items():
        cells = " | ".join(f"{100 * x:.0f}%" for x in v)
        lines.append(f"| {method} | {start_set} | {cells} | {100 * sum(v) / len(v):.0f}% |")
    return "\n".join(lines)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suite", default="aliasing", choices=["homing", "aliasing"])
    ap.add_argument("--seeds", default="0,1,2,3,4")
    a = ap.parse_args()
    seeds = [int(v) for v in a.seeds.split(",")]
    print(table(spread(a.suite, seeds), seeds))
