"""Recall's cost against the number of locations m, one thread: a predictive memory
(history 8) whose addresses are the training perceptions of the example aliasing
arena (`initialize`, init="samples": one location per pair, as the protocol
trains them) with 12, 48 and 192 demonstrations per route (m about 7k, 28k and
112k), recalled at the protocol's recall temperature 0.05 over 2,000 held-out
perceptions (another seed's recordings). With the index (the default) and with
the full scan (`PSDM_INDEX=off`, a child process); the same outputs either way.
Prints a markdown table; never fails on time.

    .venv/bin/python benches/bench_recall.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np

import psdm
from psdm.experiments import PROTOCOL
from psdm.experiments.suites import builtin_arena
from psdm.experiments.training import record_demos

SIZES = (12, 48, 192)


def step_ms(per_route: int) -> tuple[int, float, str]:
    arena = psdm.Arena.load(builtin_arena("aliasing"))
    demos, _ = record_demos(arena, 0, replace(PROTOCOL, demos_per_route=per_route))
    probe, _ = record_demos(arena, 1, replace(PROTOCOL, demos_per_route=1))
    P = np.concatenate([d.perception for d in demos])
    M = np.concatenate([d.motor for d in demos])
    mu, sd = P.mean(0), P.std(0) + 1e-12
    Q = (np.concatenate([d.perception for d in probe])[:2000] - mu) / sd
    mem = psdm.PredictiveSDM(locations=len(P), history=8, init="samples", seed=0)
    mem.initialize([((d.perception - mu) / sd, d.motor) for d in demos])
    mem.predict(Q[:20], temperature=0.05)  # builds the index
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        out = mem.predict(Q, temperature=0.05)
        best = min(best, time.perf_counter() - t0)
    del M
    return len(P), 1000 * best / len(Q), out.tobytes().hex()[:16]


def main() -> None:
    if len(sys.argv) > 1:  # a child: one size, printed for the parent
        with psdm.threads(1):
            m, ms, digest = step_ms(int(sys.argv[1]))
        print(m, ms, digest)
        return
    print("| m | step, index (ms) | step, full scan (ms) | same outputs |")
    print("|---|---|---|---|")
    for per_route in SIZES:
        runs = {}
        for index in ("on", "off"):
            env = dict(os.environ, PSDM_INDEX=index)
            r = subprocess.run([sys.executable, __file__, str(per_route)], env=env, capture_output=True, text=True)
            if r.returncode != 0:
                raise SystemExit(r.stderr)
            m, ms, digest = r.stdout.split()
            runs[index] = (int(m), float(ms), digest)
        (m, on, d_on), (_, off, d_off) = runs["on"], runs["off"]
        print(f"| {m:,} | {on:.3f} | {off:.3f} | {d_on == d_off} |", flush=True)


if __name__ == "__main__":
    main()
