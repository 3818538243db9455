"""The critical distance of Kanerva's SDM (n = 1000 bits, m = 1,000,000 hard
locations, activation radius 451, T = 10,000 random words written
autoassociatively), after Brogliato, Chada & Linhares, "Sparse distributed memory:
understanding the speed and robustness of expert memory" (Frontiers in Human
Neuroscience, 2014): about 209 bits by the analytic model without
autocorrelation, about 221 in their simulation.

A cue at distance x from a stored word is read once; the curve is the distance of
the result from the word against x. Below the critical distance a read moves
closer to the word (y < x), above it farther; the crossing y = x is reported.

    .venv/bin/python benches/kanerva_critical_distance.py [--locations 1000000] [--writes 10000]

Writes benches/out/kanerva_critical_distance.{json,svg}. Needs about 4 GB of memory
for the i32 counters at the full size.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import drawsvg as dw
import numpy as np

import psdm
from psdm.atomic import write_atomic

OUT = Path(__file__).resolve().parent / "out"


def flip(word: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    cue = word.copy()
    cue[rng.choice(word.size, k, replace=False)] ^= 1
    return cue


def crossing(xs: np.ndarray, ys: np.ndarray) -> float:
    """The first x where the curve crosses y = x from below, linearly interpolated."""
    d = ys - xs
    for i in range(1, len(xs)):
        if d[i - 1] < 0 <= d[i]:
            return float(xs[i - 1] + (xs[i] - xs[i - 1]) * (-d[i - 1]) / (d[i] - d[i - 1]))
    return float("nan")


def plot(xs: np.ndarray, ys: np.ndarray, critical: float, title: str) -> dw.Drawing:
    w, h, m = 520.0, 420.0, 50.0
    d = dw.Drawing(w, h)
    d.append(dw.Rectangle(0, 0, w, h, fill="white"))
    n = 500.0

    def p(x: float, y: float) -> tuple[float, float]:
        return m + (w - 2 * m) * x / n, h - m - (h - 2 * m) * y / n

    d.append(dw.Line(*p(0, 0), *p(n, 0), stroke="black"))
    d.append(dw.Line(*p(0, 0), *p(0, n), stroke="black"))
    d.append(dw.Line(*p(0, 0), *p(n, n), stroke="#999999", stroke_dasharray="4,4"))
    pts = [c for x, y in zip(xs, ys, strict=True) for c in p(x, y)]
    d.append(dw.Lines(*pts, fill="none", stroke="#1f5fbf", stroke_width=2))
    for v in (0, 100, 200, 300, 400, 500):
        d.append(dw.Text(str(v), 11, *p(v, -28)))
        d.append(dw.Text(str(v), 11, m - 35, p(0, v)[1] + 4))
    d.append(dw.Text("distance of the cue (bits)", 12, w / 2 - 70, h - 8))
    d.append(dw.Text("distance after one read", 12, 8, 20))
    d.append(dw.Text(f"{title}: critical distance {critical:.0f} bits", 12, m + 10, m - 10))
    return d


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--locations", type=int, default=1_000_000)
    ap.add_argument("--bits", type=int, default=1000)
    ap.add_argument("--radius", type=int, default=451)
    ap.add_argument("--writes", type=int, default=10_000)
    ap.add_argument("--samples", type=int, default=6, help="stored words probed per cue distance")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    mem = psdm.KanervaSDM(locations=args.locations, address_bits=args.bits, radius=args.radius, seed=args.seed)
    words = rng.integers(0, 2, (args.writes, args.bits), dtype=np.uint8)
    for start in range(0, args.writes, 500):
        mem.write_many(words[start : start + 500], words[start : start + 500])
    t_write = time.perf_counter() - t0
    xs = np.arange(0, 501, 20)
    ys = []
    t1 = time.perf_counter()
    for x in xs:
        probes = [words[int(i)] for i in rng.choice(args.writes, args.samples, replace=False)]
        cues = np.stack([flip(wd, int(x), rng) for wd in probes])
        read = mem.read_many(cues)
        ys.append(float(np.mean([np.sum(r != wd) for r, wd in zip(read, probes, strict=True)])))
    t_read = time.perf_counter() - t1
    ys_arr = np.array(ys)
    critical = crossing(xs.astype(float), ys_arr)
    result = {
        "locations": args.locations,
        "bits": args.bits,
        "radius": args.radius,
        "writes": args.writes,
        "samples_per_distance": args.samples,
        "cue_distance": xs.tolist(),
        "distance_after_read": ys,
        "critical_distance_bits": critical,
        "published": {"analytic_without_autocorrelation": 209, "brogliato_2014_simulation": 221},
        "write_secs": t_write,
        "read_secs": t_read,
    }
    OUT.mkdir(exist_ok=True)
    write_atomic(OUT / "kanerva_critical_distance.json", json.dumps(result, indent=1).encode())
    svg = plot(
        xs.astype(float), ys_arr, critical, f"n={args.bits}, m={args.locations}, r={args.radius}, T={args.writes}"
    )
    write_atomic(OUT / "kanerva_critical_distance.svg", svg.as_svg().encode())
    print(f"critical distance {critical:.1f} bits (published: ~209 analytic, ~221 simulated)")
    print(f"{args.writes} writes in {t_write:.1f} s, {len(xs) * args.samples} reads in {t_read:.1f} s")


if __name__ == "__main__":
    main()
