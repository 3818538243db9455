"""docs/results.md's "over seeds" table from a many-seed evaluation: `psdm eval
--seeds` runs the seeds (each in full: its own demonstrations, memories, starts
and noise) and pools them in results.json's aggregates; this prints the success
per seed beside the pooled rate and the worst seed, one row per method and start
set (and shared length, for the sweep).

    .venv/bin/psdm eval --suite aliasing --seeds 0-4 -o results/seeds
    .venv/bin/python scripts/seed_spread.py results/seeds/results.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from psdm.experiments.aggregate import arena_labels, record_label


def table(doc: dict) -> str:
    seeds = sorted({s["seed"] for s in doc["suites"]})
    sweep = any("shared_length_m" in a for a in doc["aggregates"])
    head = "| arena | method | start set |" + (" L (m) |" if sweep else "")
    head += "".join(f" seed {s} |" for s in seeds) + " pooled | worst |"
    lines = [head, "|---|---|---|" + ("---|" if sweep else "") + "---|" * (len(seeds) + 2)]
    per = {}
    labels = arena_labels(doc["suites"])
    for s in doc["suites"]:
        for r in s["results"]:
            key = (record_label(s, labels), r["method"], r["start_set"], r.get("shared_length_m"))
            per.setdefault(key, {})[s["seed"]] = r["success_rate"]
    for a in doc["aggregates"]:
        key = (a["arena"], a["method"], a["start_set"], a.get("shared_length_m"))
        cells = "".join(f" {100 * per[key][s]:.0f}% |" if s in per[key] else " - |" for s in seeds)
        lead = f"| {a['arena']} | {a['method']} | {a['start_set']} |" + (
            f" {a['shared_length_m']:g} |" if sweep else ""
        )
        lines.append(f"{lead}{cells} {100 * a['success_rate']:.1f}% | {100 * a['success_min']:.0f}% |")
    return "\n".join(lines)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", type=Path, help="results.json of `psdm eval --seeds ...`")
    print(table(json.loads(ap.parse_args().results.read_text())))
