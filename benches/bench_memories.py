"""Side-by-side speed of the self-organizing / predictive SDM: psdm against a
straightforward vectorised numpy implementation of the same equations (one numpy
step per training pair, the way a researcher would write it), and the simulator.

Run with ``make bench``. Prints a table; never fails on time.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import psdm

ROOT = Path(__file__).resolve().parents[1]


def numpy_fit(W, counts, banks, P, M, lam, beta):
    """Equations 1-4 with the predictive banks, one numpy step per pair."""
    H = banks.shape[0]
    past = []
    for t in range(len(P)):
        d2 = np.sum((W - P[t]) ** 2, axis=1)
        a = -(d2 - d2.min()) / lam
        s = np.exp(a)
        s /= s.sum()
        W += (s / counts)[:, None] * (P[t] - W)
        counts += s
        past = [s, *past][:H]
        for i, si in enumerate(past):
            banks[i] += beta * si[:, None] * (M[t] - banks[i])


def best_of(fn, repeats: int = 3) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_training(m: int, n: int, k: int, history: int, steps: int) -> None:
    rng = np.random.default_rng(0)
    P = rng.normal(size=(steps, n))
    M = rng.normal(size=(steps, k))
    kw = dict(locations=m, input_dim=n, output_dim=k, temperature_start=1.0, temperature_end=1.0)
    mem = psdm.PredictiveSDM(history=history, **kw)
    mem.initialize(P, M)
    t_fit = best_of(lambda: mem.fit(P, M, warm_start=True))
    step = psdm.PredictiveSDM(history=history, **kw)

    def per_step() -> None:
        for t in range(steps):
            step.partial_fit(P[t], M[t])

    t_partial = best_of(per_step)
    W, c, B = mem.addresses.copy(), mem.counts.copy(), mem.banks.copy()
    np_steps = max(20, min(steps, 2_000_000 // (m * (n + history * k))))
    t_np = best_of(lambda: numpy_fit(W, c, B, P[:np_steps], M[:np_steps], 1.0, 0.2), 1)
    rate = lambda t, s=steps: s / t  # noqa: E731
    print(
        f"| {m:>6} | {n:>3} | {history:>2} | {rate(t_fit):>12,.0f} | {rate(t_partial):>12,.0f} "
        f"| {np_steps / t_np:>10,.0f} | {rate(t_fit) / (np_steps / t_np):>7.1f}x |"
    )


def memory_bandwidth() -> float:
    """This machine's copy bandwidth in bytes/s (read + write of a 512 MB array)."""
    a = np.ones(64 * 1024 * 1024)
    b = np.empty_like(a)
    t = best_of(lambda: np.copyto(b, a), 5)
    return 2 * a.nbytes / t


def bench_kanerva(locations: int, bits: int, radius: int) -> None:
    """One scan of m addresses of n bits: psdm against numpy on packed uint64 words
    (np.bitwise_count), with the effective bandwidth over the address bytes."""
    rng = np.random.default_rng(0)
    mem = psdm.KanervaSDM(locations=locations, address_bits=bits, radius=radius, data_bits=8)
    q = rng.integers(0, 2, bits, dtype=np.uint8)
    t_psdm = best_of(lambda: mem.activated(q), 10)
    words = (bits + 63) // 64
    packed = rng.integers(0, 2**63, (locations, words), dtype=np.uint64)
    qw = rng.integers(0, 2**63, words, dtype=np.uint64)
    t_np = best_of(lambda: np.flatnonzero(np.bitwise_count(packed ^ qw).sum(axis=1) <= radius), 3)
    nbytes = locations * words * 8
    bw = memory_bandwidth()
    print(f"| psdm     | {1000 * t_psdm:>8.2f} | {nbytes / t_psdm / 1e9:>6.2f} | {nbytes / t_psdm / bw:>6.0%} |")
    print(f"| numpy    | {1000 * t_np:>8.2f} | {nbytes / t_np / 1e9:>6.2f} | {nbytes / t_np / bw:>6.0%} |")
    print(f"\nmemory bandwidth (numpy copy, read + write): {bw / 1e9:.1f} GB/s")


def bench_sim(steps: int) -> None:
    for name in ("homing", "aliasing"):
        arena = psdm.Arena.load(ROOT / "examples" / "arenas" / f"{name}.toml")
        starts = np.array([arena.start_pose(r) for r in arena.route_names] * 8)
        teacher = psdm.Teacher(arena, arena.route_names[0])
        far = (-100.0, -100.0, 0.1)
        t0 = time.perf_counter()
        res = psdm.run_trials(arena, teacher, starts, goal=far, seeds=1, max_steps=steps)
        t = time.perf_counter() - t0
        total = sum(r.steps for r in res)
        print(f"| {name:<9} | {len(starts):>6} | {total / t:>14,.0f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args()
    print("## SO/predictive SDM training, steps per second\n")
    print("|      m |   n |  H | psdm fit     | partial_fit  | numpy      | fit/numpy |")
    print("|-------:|----:|---:|-------------:|-------------:|-----------:|----------:|")
    for m in (256, 4096, 65536):
        for n in (16, 64):
            bench_training(m, n, 2, 8, args.steps if m < 65536 else args.steps // 10)
    print("\n## Kanerva scan, n = 1000, m = 1,000,000, radius 451\n")
    print("| who      | ms/scan  | GB/s   | of bw  |")
    print("|----------|---------:|-------:|-------:|")
    bench_kanerva(1_000_000, 1000, 451)
    print("\n## Simulation (trial batches, all threads), steps per second\n")
    print("| arena     | trials | steps/s        |")
    print("|-----------|-------:|---------------:|")
    bench_sim(1000)


if __name__ == "__main__":
    main()
