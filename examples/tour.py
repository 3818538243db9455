"""A short tour of the memories on synthetic data: aliasing resolved by history.

Two demonstrations pass through the same perceptions in their middle stretch
but need different actions there; only a memory that remembers where it came
from can tell them apart.
"""

from __future__ import annotations

import numpy as np

import psdm


def demonstrations(rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    """Route A and route B: distinct starts, a shared (aliased) middle, distinct ends."""
    t = np.linspace(0.0, 1.0, 30)
    shared = np.stack([np.cos(3 * t), np.sin(3 * t)], axis=1)
    demos = []
    for sign in (+1.0, -1.0):
        start = np.stack([t - 1.0, sign * (1.0 - t)], axis=1)
        P = np.concatenate([start, shared]) + rng.normal(scale=0.01, size=(60, 2))
        M = np.concatenate([np.full((30, 1), sign), np.full((30, 1), sign)])
        demos.append((P, M))
    return demos


def main() -> None:
    rng = np.random.default_rng(0)
    demos = demonstrations(rng)
    kw = dict(locations=60, input_dim=2, output_dim=1, seed=0, temperature_end=0.002)
    plain = psdm.SelfOrganizingSDM(**kw).fit(demos, epochs=5)
    predictive = psdm.PredictiveSDM(history=32, **kw).fit(demos, epochs=5)
    print(f"{'memory':<22} {'route':>5} {'correct sign in the shared stretch':>36}")
    for name, mem in (("SelfOrganizingSDM", plain), ("PredictiveSDM(h=32)", predictive)):
        for route, (P, M) in zip("AB", demos, strict=True):
            out = mem.predict(P)[30:, 0]
            share = float(np.mean(np.sign(out) == M[30:, 0]))
            print(f"{name:<22} {route:>5} {share:>36.2f}")


if __name__ == "__main__":
    main()
