"""Recall's cost against the number of locations m, one thread: a predictive memory
(history 8) whose addresses are the training perceptions of the example aliasing
arena (`initialize`, init="samples": one location per pair, as the protocol
trains them) with 12, 48 and 192 demonstrations per route (m about 7k, 28k and
112k), recalled at the protocol's recall temperature 0.05 over 2,000 held-out
perceptions (another seed's recordings). With the index (the default) and with
the full scan (`PSDM_INDEX=off`, a child process); the same outputs either way.

Side by side on the same addresses and probes, one thread each: scipy's
`cKDTree` finding the same set (the nearest address, then `query_ball_point`
within the cut's radius, sqrt(d_min^2 + 52 lambda)), and scikit-learn's
`KNeighborsRegressor.predict` (k-d tree, 10 neighbours, distance weights; a
different estimator, shown for its speed), each when installed (`pip install
psdm[sklearn]` brings both). Prints markdown tables; never fails on time.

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
CUT = 52.0  # psdm's saliency::CUT


def peers_ms(W: np.ndarray, M: np.ndarray, Q: np.ndarray, temperature: float) -> tuple[str, str, str]:
    """Per probe (ms): cKDTree nearest + ball, the ball's mean size, KNeighborsRegressor.predict."""
    try:
        from scipy.spatial import cKDTree
        from sklearn.neighbors import KNeighborsRegressor
    except ImportError as e:
        return (f"not installed ({e.name})",) * 3
    tree = cKDTree(W)
    reps = 3

    def ball() -> int:
        d1, _ = tree.query(Q, k=1, workers=1)
        sets = tree.query_ball_point(Q, np.sqrt(d1**2 + CUT * temperature), workers=1)
        return sum(len(s) for s in sets)

    t_ball = min(timed(ball) for _ in range(reps))
    kept = ball() / len(Q)
    knn = KNeighborsRegressor(n_neighbors=10, weights="distance", algorithm="kd_tree", n_jobs=1).fit(W, M)
    t_knn = min(timed(lambda: knn.predict(Q)) for _ in range(reps))
    return f"{1000 * t_ball / len(Q):.3f}", f"{kept:,.0f}", f"{1000 * t_knn / len(Q):.3f}"


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def step_ms(per_route: int) -> tuple[int, float, str, tuple[str, str, str]]:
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
    peers = peers_ms(mem.addresses, M, Q, 0.05)
    return len(P), 1000 * best / len(Q), out.tobytes().hex()[:16], peers


def main() -> None:
    if len(sys.argv) > 1:  # a child: one size, printed for the parent
        with psdm.threads(1):
            m, ms, digest, peers = step_ms(int(sys.argv[1]))
        print(m, ms, digest, "|".join(peers))
        return
    print(
        "| m | step, index (ms) | step, full scan (ms) | same outputs | cKDTree, the same set (ms) "
        "| locations in the set | KNeighborsRegressor.predict (ms) |"
    )
    print("|---|---|---|---|---|---|---|")
    for per_route in SIZES:
        runs = {}
        for index in ("on", "off"):
            env = dict(os.environ, PSDM_INDEX=index)
            r = subprocess.run([sys.executable, __file__, str(per_route)], env=env, capture_output=True, text=True)
            if r.returncode != 0:
                raise SystemExit(r.stderr)
            m, ms, digest, peers = r.stdout.strip().split(" ", 3)
            runs[index] = (int(m), float(ms), digest, peers.split("|"))
        (m, on, d_on, peers), (_, off, d_off, _) = runs["on"], runs["off"]
        print(f"| {m:,} | {on:.3f} | {off:.3f} | {d_on == d_off} | {' | '.join(peers)} |", flush=True)


if __name__ == "__main__":
    main()
