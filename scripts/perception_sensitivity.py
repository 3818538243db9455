"""How far the perception moves when the robot moves along a route, across it, or
turns, against the sensor noise (docs/history/results-2026-12-16.md, "Data and capacity").

    .venv/bin/python scripts/perception_sensitivity.py [ARENA.toml] [--step 0.25] [--seed 0]

At points every `--step` m along every route of the arena (default: the built-in
aliasing arena), heading along the route, it senses the pose noise-free and after a
displacement along the route, across it, or a turn, and prints the first quartile
and the median of the squared distance between the two perceptions in the units a
memory sees (each of the 16 values divided by its standard deviation over the
arena's noisy demonstrations, as `psdm.Navigator.fit` scales them), beside the
distance that the sensor noise alone puts between two readings of the same pose.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import psdm
from psdm.experiments.protocol import PROTOCOL
from psdm.experiments.suites import builtin_arena
from psdm.experiments.training import record_demos

DISPLACEMENTS = [
    ("along the route", "along", 0.25),
    ("along the route", "along", 0.5),
    ("along the route", "along", 1.0),
    ("across the route", "across", 0.25),
    ("across the route", "across", 0.5),
    ("turned (degrees)", "turn", 5.0),
    ("turned (degrees)", "turn", 10.0),
    ("turned (degrees)", "turn", 20.0),
]


def route_poses(arena: psdm.Arena, step: float) -> list[tuple[float, float, float]]:
    """Free poses every `step` m along every route, heading along its segment."""
    out = []
    for name in arena.route_names:
        w = arena.waypoints(name)
        for a, b in zip(w[:-1], w[1:], strict=True):
            length = float(np.hypot(*(b - a)))
            heading = math.atan2(b[1] - a[1], b[0] - a[0])
            for s in np.arange(0.0, length, step):
                x, y = a + (b - a) * (s / length)
                if not arena.collides((x, y, heading)):
                    out.append((float(x), float(y), heading))
    return out


def moved(pose: tuple[float, float, float], kind: str, amount: float) -> tuple[float, float, float]:
    x, y, h = pose
    if kind == "along":
        return (x + amount * math.cos(h), y + amount * math.sin(h), h)
    if kind == "across":
        return (x - amount * math.sin(h), y + amount * math.cos(h), h)
    return (x, y, h + math.radians(amount))


def quartiles(values: list[float]) -> tuple[float, float]:
    """The first quartile and the median."""
    q1, q2 = np.percentile(values, [25, 50])
    return float(q1), float(q2)


def sensitivity(arena: psdm.Arena, step: float, seed: int) -> list[tuple[str, float, float, float]]:
    demos, _ = record_demos(arena, seed, PROTOCOL)
    scale = np.concatenate([d.perception for d in demos]).std(axis=0)
    scale[scale == 0] = 1.0
    poses = route_poses(arena, step)
    if not poses:
        raise psdm.ParameterError("the arena's routes have no free pose to sample")

    def z(pose: tuple[float, float, float], noise_seed: int | None = None) -> np.ndarray:
        noisy = noise_seed is not None
        return arena.sense(pose, noise=noisy, seed=noise_seed or 0).perception / scale

    base = [z(p) for p in poses]
    noise = [float(np.sum((z(p, 2 * i + 1) - z(p, 2 * i + 2)) ** 2)) for i, p in enumerate(poses)]
    rows = [("sensor noise alone", 0.0, *quartiles(noise))]
    for label, kind, amount in DISPLACEMENTS:
        d2 = []
        for p, zp in zip(poses, base, strict=True):
            q = moved(p, kind, amount)
            if kind == "turn" or (0 < q[0] < arena.size[0] and 0 < q[1] < arena.size[1] and not arena.collides(q)):
                d2.append(float(np.sum((z(q) - zp) ** 2)))
        rows.append((label, amount, *quartiles(d2)))
    return rows


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("arena", nargs="?", type=Path, default=None)
    ap.add_argument("--step", type=float, default=0.25)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    arena = psdm.Arena.load(a.arena if a.arena is not None else builtin_arena("aliasing"))
    print(f"arena {arena.name}: squared distance between perceptions (standardised units)")
    print("| displacement | amount | first quartile of d^2 | median d^2 |")
    print("|---|---|---|---|")
    for label, amount, q1, q2 in sensitivity(arena, a.step, a.seed):
        print(f"| {label} | {amount:g} | {q1:.3f} | {q2:.3f} |")
