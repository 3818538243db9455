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
predictive-sdm[sklearn]` brings both). Prints markdown tables; never fails on time.

Two ways for the memory to grow: **denser** (more demonstrations of the same
routes, as above) and **wider** (the protocol's 12 demonstrations per route, over
more places: the example aliasing arena, then arenas of `scripts/generality.py`'s
family added until m reaches about 28k and 110k; the probes are held-out
perceptions from every arena in the memory).

    .venv/bin/python benches/bench_recall.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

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


def denser(per_route: int) -> tuple[list[psdm.Demonstration], np.ndarray, int]:
    """The aliasing arena's routes, `per_route` demonstrations each; 2,000 probes."""
    arena = psdm.Arena.load(builtin_arena("aliasing"))
    demos, _ = record_demos(arena, 0, replace(PROTOCOL, demos_per_route=per_route))
    probe, _ = record_demos(arena, 1, replace(PROTOCOL, demos_per_route=1))
    return demos, np.concatenate([d.perception for d in probe])[:2000], 1


def wider(locations: int) -> tuple[list[psdm.Demonstration], np.ndarray, int]:
    """The protocol's demonstrations of the aliasing arena, then of generated arenas
    until there are at least 97% of `locations` pairs; 2,000 probes drawn at random
    (seeded) from the held-out recordings of all those arenas together."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    from generality import KINDS, arena_toml

    arenas = [psdm.Arena.load(builtin_arena("aliasing"))]
    arenas += [psdm.Arena.from_toml(arena_toml(kind, v)) for v in range(8) for kind in KINDS]
    demos, probes, used = [], [], 0
    for arena in arenas:
        if sum(len(d.perception) for d in demos) >= 0.97 * locations:
            break
        demos += record_demos(arena, 0, PROTOCOL)[0]
        probes += [d.perception for d in record_demos(arena, 1, replace(PROTOCOL, demos_per_route=1))[0]]
        used += 1
    pool = np.concatenate(probes)
    pick = np.random.default_rng(0).choice(len(pool), min(2000, len(pool)), replace=False)
    return demos, pool[np.sort(pick)], used


def step_ms(regime: str, size: int) -> tuple[int, int, float, str, tuple[str, str, str]]:
    demos, probes, arenas = denser(size) if regime == "denser" else wider(size)
    P = np.concatenate([d.perception for d in demos])
    M = np.concatenate([d.motor for d in demos])
    mu, sd = P.mean(0), P.std(0) + 1e-12
    Q = (probes - mu) / sd
    mem = psdm.PredictiveSDM(locations=len(P), history=8, init="samples", seed=0)
    mem.initialize([((d.perception - mu) / sd, d.motor) for d in demos])
    mem.predict(Q[:20], temperature=0.05)  # builds the index
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        out = mem.predict(Q, temperature=0.05)
        best = min(best, time.perf_counter() - t0)
    peers = peers_ms(mem.addresses, M, Q, 0.05)
    return arenas, len(P), 1000 * best / len(Q), out.tobytes().hex()[:16], peers


#: (regime, sizes): demonstrations per route when denser, target locations when wider.
REGIMES = (("denser", SIZES), ("wider", (7_000, 28_000, 110_000)))


def main() -> None:
    if len(sys.argv) > 1:  # a child: one memory, printed for the parent
        with psdm.threads(1):
            arenas, m, ms, digest, peers = step_ms(sys.argv[1], int(sys.argv[2]))
        print(arenas, m, ms, digest, "|".join(peers))
        return
    for regime, sizes in REGIMES:
        print(
            f"\n{regime}: more demonstrations of the same routes\n"
            if regime == "denser"
            else f"\n{regime}: more places\n"
        )
        print(
            "| arenas | m | step, index (ms) | step, full scan (ms) | same outputs | cKDTree, the same set (ms) "
            "| locations in the set | KNeighborsRegressor.predict (ms) |"
        )
        print("|---|---|---|---|---|---|---|---|")
        for size in sizes:
            runs = {}
            for index in ("on", "off"):
                env = dict(os.environ, PSDM_INDEX=index)
                r = subprocess.run(
                    [sys.executable, __file__, regime, str(size)], env=env, capture_output=True, text=True
                )
                if r.returncode != 0:
                    raise SystemExit(r.stderr)
                arenas, m, ms, digest, peers = r.stdout.strip().split(" ", 4)
                runs[index] = (int(arenas), int(m), float(ms), digest, peers.split("|"))
            (arenas, m, on, d_on, peers), (_, _, off, d_off, _) = runs["on"], runs["off"]
            print(f"| {arenas} | {m:,} | {on:.3f} | {off:.3f} | {d_on == d_off} | {' | '.join(peers)} |", flush=True)


if __name__ == "__main__":
    main()
