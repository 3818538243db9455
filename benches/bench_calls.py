"""What one call from Python costs: a navigation step of a small memory and the
reads of its properties, which go through the native handle's `info()` dict
(docs/architecture.md). Best of five runs of 2,000 calls each, after 20,000
warm-up steps; prints microseconds per call and never fails on time.

    .venv/bin/python benches/bench_calls.py
"""

from __future__ import annotations

import time

import numpy as np

import psdm


def per_call(fn, calls: int = 2000, runs: int = 5) -> float:  # type: ignore[no-untyped-def]
    best = float("inf")
    for _ in range(runs):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


def main() -> None:
    rng = np.random.default_rng(0)
    P, M = rng.normal(size=(500, 16)), rng.normal(size=(500, 2))
    memory = psdm.PredictiveSDM(locations=200, history=8).fit(P, M)
    p = P[0]
    for _ in range(20_000):
        memory.act(p)
    calls = {
        "PredictiveSDM.act (m = 200, n = 16, history 8)": lambda: memory.act(p),
        "PredictiveSDM.locations": lambda: memory.locations,
        "PredictiveSDM.temperature": lambda: memory.temperature,
    }
    print("| call | us per call |")
    print("|---|---:|")
    for name, fn in calls.items():
        print(f"| {name} | {per_call(fn) * 1e6:.2f} |")


if __name__ == "__main__":
    main()
