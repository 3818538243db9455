"""Side-by-side speed, in one run on one machine: the self-organizing / predictive
SDM against a straightforward vectorised numpy implementation of the same
equations (one numpy step per training pair, the way a researcher would write it),
Kanerva's scan against numpy on packed words and against the `sdm` package's C
pthread scanner (when installed: `make bench` tries), both against this machine's
memory bandwidth, the simulator, and the speed-up from 1 to 2 threads.

Run with ``make bench``. Prints markdown tables; never fails on time. torch is
not compared: from PyPI it comes with the CUDA wheels (several GB), and the CPU
wheels live on download.pytorch.org, which this project's machines cannot reach.
"""

from __future__ import annotations

import os

# numpy's OpenBLAS threads spin after a BLAS call and would take a core from
# whatever runs next; nothing here uses BLAS.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import psdm  # noqa: E402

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


def step_bytes(m: int, n: int, k: int, history: int) -> int:
    """Bytes a training step must move at least: the addresses read twice (the
    distances, then the update) and written once, the counters and the H motor
    banks read and written once, the H saliency vectors read, the new one written."""
    h = history + 1
    return 8 * m * (3 * n + 2 + 2 * h * k + h + 1)


def bench_training(m: int, n: int, k: int, history: int, steps: int, bw: float) -> None:
    rng = np.random.default_rng(0)
    P = rng.normal(size=(steps, n))
    M = rng.normal(size=(steps, k))
    kw = dict(locations=m, input_dim=n, output_dim=k, temperature_start=1.0, temperature_end=1.0)
    # History 0 is the plain self-organizing memory (seed section 3), one motor bank.
    make = (
        (lambda: psdm.SelfOrganizingSDM(**kw)) if history == 0 else (lambda: psdm.PredictiveSDM(history=history, **kw))
    )
    mem = make()
    mem.initialize(P, M)
    t_fit = best_of(lambda: mem.fit(P, M, warm_start=True), 5)
    step = make()

    def per_step() -> None:
        for t in range(steps):
            step.partial_fit(P[t], M[t])

    t_partial = best_of(per_step)
    banks = mem.motors if history == 0 else mem.banks
    W, c, B = mem.addresses.copy(), mem.counts.copy(), banks.reshape(history + 1, m, k).copy()
    np_steps = max(20, min(steps, 2_000_000 // (m * (n + history * k))))
    t_np = best_of(lambda: numpy_fit(W, c, B, P[:np_steps], M[:np_steps], 1.0, 0.2), 3)
    rate = lambda t, s=steps: s / t  # noqa: E731
    gbs = rate(t_fit) * step_bytes(m, n, k, history)
    print(
        f"| {m:>6} | {n:>3} | {history:>2} | {rate(t_fit):>12,.0f} | {rate(t_partial):>12,.0f} "
        f"| {np_steps / t_np:>10,.0f} | {rate(t_fit) / (np_steps / t_np):>7.1f}x "
        f"| {gbs / 1e9:>6.2f} | {gbs / bw:>6.0%} |"
    )


def memory_bandwidth() -> float:
    """This machine's copy bandwidth in bytes/s (read + write of a 512 MB array)."""
    a = np.ones(64 * 1024 * 1024)
    b = np.empty_like(a)
    t = best_of(lambda: np.copyto(b, a), 5)
    return 2 * a.nbytes / t


def sdm_package() -> tuple[object | None, str]:
    """The `sdm` package (Brogliato's C implementation), or why it is not here."""
    try:
        import sdm  # type: ignore[import-not-found]
    except ImportError as e:
        return None, (
            f"not installed ({e}); `make bench` runs benches/install_sdm.sh, which needs Debian's "
            "ocl-icd-opencl-dev, opencl-headers and libbsd-dev (root) and then pip-installs sdm==1.6.0"
        )
    return sdm, "sdm 1.6.0, AddressSpace.scan_thread2 (pthreads)"


def bench_kanerva(locations: int, bits: int, radius: int, bw: float) -> None:
    """One scan of m addresses of n bits: psdm against numpy on packed uint64 words
    (np.bitwise_count) and the sdm package, with the effective bandwidth over the
    address bytes."""
    rng = np.random.default_rng(0)
    mem = psdm.KanervaSDM(locations=locations, address_bits=bits, radius=radius, data_bits=8)
    q = rng.integers(0, 2, bits, dtype=np.uint8)
    words = (bits + 63) // 64
    nbytes = locations * words * 8
    rows = [(f"psdm ({psdm.KanervaSDM.kernel()})", best_of(lambda: mem.activated(q), 10))]
    packed = rng.integers(0, 2**63, (locations, words), dtype=np.uint64)
    qw = rng.integers(0, 2**63, words, dtype=np.uint64)
    rows.append(("numpy", best_of(lambda: np.flatnonzero(np.bitwise_count(packed ^ qw).sum(axis=1) <= radius), 3)))
    sdm, why = sdm_package()
    if sdm is not None:
        space = sdm.AddressSpace.init_random(bits, locations)  # type: ignore[attr-defined]
        bs = sdm.Bitstring.init_random(bits)  # type: ignore[attr-defined]
        threads = os.cpu_count() or 1
        rows.append((f"sdm ({threads} threads)", best_of(lambda: space.scan_thread2(bs, radius, threads), 5)))
    for who, t in rows:
        print(f"| {who:<16} | {1000 * t:>8.2f} | {nbytes / t / 1e9:>6.2f} | {nbytes / t / bw:>6.0%} |")
    print(f"\nsdm package: {why}")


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


def probe(name: str) -> float:
    """One measurement for the speed-up table (run in a child with RAYON_NUM_THREADS)."""
    if name == "kanerva-scan":
        mem = psdm.KanervaSDM(locations=1_000_000, address_bits=1000, radius=451, data_bits=8)
        q = np.random.default_rng(0).integers(0, 2, 1000, dtype=np.uint8)
        return 1.0 / best_of(lambda: mem.activated(q), 10)
    if name == "fit-65536":
        rng = np.random.default_rng(0)
        P, M = rng.normal(size=(200, 16)), rng.normal(size=(200, 2))
        kw = dict(locations=65536, input_dim=16, output_dim=2, temperature_start=1.0, temperature_end=1.0)
        mem = psdm.PredictiveSDM(history=8, **kw)
        mem.initialize(P, M)
        return 200 / best_of(lambda: mem.fit(P, M, warm_start=True), 3)
    if name == "trials":
        arena = psdm.Arena.load(ROOT / "examples" / "arenas" / "aliasing.toml")
        starts = np.array([arena.start_pose(r) for r in arena.route_names] * 16)
        teacher = psdm.Teacher(arena, arena.route_names[0])
        t = best_of(lambda: psdm.run_trials(arena, teacher, starts, goal=(-100.0, -100.0, 0.1), seeds=1, max_steps=500))
        return len(starts) / t
    raise SystemExit(f"unknown probe {name!r}")


def speedups() -> None:
    units = {"kanerva-scan": "scans/s", "fit-65536": "steps/s", "trials": "trials/s"}
    for name, unit in units.items():
        rates = []
        for threads in (1, 2):
            env = os.environ | {"RAYON_NUM_THREADS": str(threads)}
            out = subprocess.run(
                [sys.executable, __file__, "--probe", name], env=env, capture_output=True, text=True, check=True
            )
            rates.append(float(out.stdout))
        print(f"| {name:<13} | {unit:<8} | {rates[0]:>10,.1f} | {rates[1]:>10,.1f} | {rates[1] / rates[0]:>5.2f}x |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--probe", help=argparse.SUPPRESS)
    ap.add_argument("--small", action="store_true", help="only the training rows of m = 256 (seconds)")
    args = ap.parse_args()
    if args.probe:
        print(probe(args.probe))
        return
    bw = memory_bandwidth()
    if args.small:
        print("|      m |   n |  H | psdm fit     | partial_fit  | numpy      | fit/numpy |   GB/s | of bw  |")
        print("|-------:|----:|---:|-------------:|-------------:|-----------:|----------:|-------:|-------:|")
        for n, history in ((16, 0), (16, 8)):
            bench_training(256, n, 2, history, args.steps, bw)
        return
    print(f"memory bandwidth (numpy copy of 512 MB, read + write): {bw / 1e9:.1f} GB/s\n")
    print("## SO/predictive SDM training, steps per second\n")
    print("|      m |   n |  H | psdm fit     | partial_fit  | numpy      | fit/numpy |   GB/s | of bw  |")
    print("|-------:|----:|---:|-------------:|-------------:|-----------:|----------:|-------:|-------:|")
    for m in (256, 4096, 65536):
        for n in (16, 64):
            bench_training(m, n, 2, 8, args.steps if m < 65536 else args.steps // 10, bw)
    for m in (256, 4096):  # the plain self-organizing memory
        bench_training(m, 16, 2, 0, args.steps, bw)
    print("\n## Kanerva scan, n = 1000, m = 1,000,000, radius 451\n")
    print("| who              | ms/scan  | GB/s   | of bw  |")
    print("|------------------|---------:|-------:|-------:|")
    bench_kanerva(1_000_000, 1000, 451, bw)
    print("\n## Simulation (trial batches, all threads), steps per second\n")
    print("| arena     | trials | steps/s        |")
    print("|-----------|-------:|---------------:|")
    bench_sim(1000)
    print("\n## From 1 to 2 threads (RAYON_NUM_THREADS)\n")
    print("| work          | unit     |   1 thread |  2 threads | speed-up |")
    print("|---------------|----------|-----------:|-----------:|---------:|")
    speedups()


if __name__ == "__main__":
    main()
