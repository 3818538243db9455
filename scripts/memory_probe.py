"""The destination navigators at one memory size with some of the memory's
constructor parameters changed (docs/results.md, "Memory size"): the aliasing
suite, seeds 0-2, the belief and the told-goal methods, route starts and (told)
anywhere and kidnapped.

    .venv/bin/python scripts/memory_probe.py [--locations N] [--set NAME=VALUE ...]

`--set` overrides a `psdm.PredictiveSDM` parameter (temperature_start,
temperature_end, beta, initial_count) for both methods, as a diagnosis of what
the memory size changes; the suites' protocol has no such knob, on purpose.
Prints the pooled success per method and start set, and the worst seed.
"""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any

import psdm.experiments.methods as methods
from psdm.experiments import PROTOCOL, evaluate

METHODS = ("predictive-h8-uniform-belief", "predictive-h8-uniform-goal")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--locations", type=int, default=None, help="default: one per training pair")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--seeds", default="0,1,2")
    a = ap.parse_args()
    overrides: dict[str, Any] = {}
    for item in a.set:
        name, _, value = item.partition("=")
        overrides[name] = float(value)
    plain = methods.new_memory

    def changed(kind: str, **kw: Any) -> Any:
        return plain(kind, **(kw | overrides))

    methods.new_memory = changed  # type: ignore[assignment]
    protocol = dataclasses.replace(PROTOCOL, methods=METHODS, locations=a.locations)
    doc = evaluate(["aliasing"], seeds=[int(s) for s in a.seeds.split(",")], protocol=protocol)
    for g in doc["aggregates"]:
        rate, worst = 100 * g["success_rate"], 100 * g["success_min"]
        print(f"{g['method']:30s} {g['start_set']:12s} {rate:5.1f}%  worst {worst:.0f}%")


if __name__ == "__main__":
    main()
