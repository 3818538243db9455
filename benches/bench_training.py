"""Training time against the number of training pairs N, one location per pair (the
protocol's), on the example aliasing arena's recordings with 12, 48 and 192
demonstrations per route (N about 7k, 28k and 112k): the predictive memory's fit
(history 8, uniform gamma) and the learned gamma's open-loop pass on top of it
(the same fit with gamma="learned", less the uniform one). All threads of the
machine. Prints a markdown table; never fails on time.

    .venv/bin/python benches/bench_training.py [--sizes 12,48,192]
    .venv/bin/python benches/bench_training.py --kept   # the share a sparse update would touch

With --kept: the share of locations whose saliency survives the cut
(psdm's saliency::CUT, e^-52 of the winner's) along the protocol's geometric
anneal from temperature 4 to 0.05, measured on the trained addresses of the 7k
memory for 300 of its training perceptions.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

import psdm
from psdm.experiments import PROTOCOL
from psdm.experiments.suites import builtin_arena
from psdm.experiments.training import record_demos

CUT = 52.0


def kept_share() -> None:
    arena = psdm.Arena.load(builtin_arena("aliasing"))
    demos, _ = record_demos(arena, 0, PROTOCOL)
    P = np.concatenate([d.perception for d in demos])
    mu, sd = P.mean(0), P.std(0) + 1e-12
    data = [((d.perception - mu) / sd, d.motor) for d in demos]
    mem = psdm.SelfOrganizingSDM(locations=len(P), seed=0).fit(data)
    W = mem.addresses
    S = (P - mu) / sd
    Q = S[np.random.default_rng(0).choice(len(S), 300, replace=False)]
    D = ((Q[:, None, :] - W[None, :, :]) ** 2).sum(-1)
    D -= D.min(1, keepdims=True)
    t = np.linspace(0, 1, 41)
    lam = 4.0 * (0.05 / 4.0) ** t
    kept = np.array([(D <= CUT * x).mean() for x in lam])
    print("| t / T | temperature | share kept |")
    print("|---|---|---|")
    for i in range(0, len(t), 5):
        print(f"| {t[i]:.2f} | {lam[i]:.3f} | {kept[i]:.1%} |")
    print(f"\nover the whole anneal: {kept.mean():.1%}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="12,48,192", help="demonstrations per route, comma-separated")
    ap.add_argument("--kept", action="store_true", help="the share of locations inside the cut along the anneal")
    args = ap.parse_args()
    if args.kept:
        return kept_share()
    sizes = [int(s) for s in args.sizes.split(",")]
    arena = psdm.Arena.load(builtin_arena("aliasing"))
    print("| N = m | fit, uniform gamma (s) | learned gamma's pass (s) | growth of the fit |")
    print("|---|---|---|---|")
    first = None
    for per_route in sizes:
        demos, _ = record_demos(arena, 0, replace(PROTOCOL, demos_per_route=per_route))
        P = np.concatenate([d.perception for d in demos])
        mu, sd = P.mean(0), P.std(0) + 1e-12
        data = [((d.perception - mu) / sd, d.motor) for d in demos]
        n = len(P)
        times = {}
        for gamma in ("uniform", "learned"):
            mem = psdm.PredictiveSDM(locations=n, history=8, gamma=gamma, seed=0)
            t0 = time.perf_counter()
            mem.fit(data)
            times[gamma] = time.perf_counter() - t0
        first = first or (n, times["uniform"])
        growth = f"{times['uniform'] / first[1]:.1f}x for {n / first[0]:.1f}x the pairs"
        print(f"| {n:,} | {times['uniform']:.1f} | {times['learned'] - times['uniform']:.1f} | {growth} |", flush=True)


if __name__ == "__main__":
    main()
