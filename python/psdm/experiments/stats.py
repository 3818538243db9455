"""Statistics of trial batches: Wilson intervals, SPL with geodesic shortest paths."""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

import psdm


def wilson(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The 95% Wilson score interval of a binomial proportion."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


#: The most cells the geodesic grid of SPL may have (0.1 m cells: 2,500 m^2, a
#: 50 x 50 m arena). Beyond it the grid's memory and the pure-Python scan would
#: dwarf the trials, so the suites refuse the arena before any work.
MAX_GRID_CELLS = 250_000


def check_grid(arena: psdm.Arena, cell_m: float = 0.1) -> None:
    """Raises ParameterError if the arena is too large for SPL's geodesic grid."""
    w, h = arena.size
    cells = math.ceil(w / cell_m) * math.ceil(h / cell_m)
    if cells > MAX_GRID_CELLS:
        raise psdm.ParameterError(
            f"arena '{arena.name}' is {w:g} x {h:g} m: too large for the suites' SPL, whose geodesic grid of "
            f"{cell_m} m cells would have {cells:,} cells (at most {MAX_GRID_CELLS:,}, about 50 x 50 m)"
        )


class Geodesic:
    """Shortest free-space path lengths to a goal on a grid (8-connected Dijkstra),
    with the obstacles and walls grown by the robot's half width."""

    def __init__(self, arena: psdm.Arena, goal_xy: tuple[float, float], cell_m: float = 0.1):
        check_grid(arena, cell_m)
        w, h = arena.size
        robot = arena.config["robot"]
        clearance = robot["width_m"] / 2
        self.cell = cell_m
        nx, ny = int(math.ceil(w / cell_m)), int(math.ceil(h / cell_m))
        xs = (np.arange(nx) + 0.5) * cell_m
        ys = (np.arange(ny) + 0.5) * cell_m
        free = np.ones((nx, ny), dtype=bool)
        ring = [(0.0, 0.0)] + [
            (clearance * math.cos(a), clearance * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 8, endpoint=False)
        ]
        for i, x in enumerate(xs):
            for j, y in enumerate(ys):
                for dx, dy in ring:
                    px, py = x + dx, y + dy
                    if not (0 < px < w and 0 < py < h) or arena.in_obstacle(px, py):
                        free[i, j] = False
                        break
        self.dist = np.full((nx, ny), np.inf)
        gi, gj = self._cell(goal_xy)
        self.dist[gi, gj] = 0.0
        heap = [(0.0, gi, gj)]
        steps = [(di, dj, cell_m * math.hypot(di, dj)) for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj]
        while heap:
            d, i, j = heapq.heappop(heap)
            if d > self.dist[i, j]:
                continue
            for di, dj, c in steps:
                a, b = i + di, j + dj
                if 0 <= a < nx and 0 <= b < ny and free[a, b] and d + c < self.dist[a, b]:
                    self.dist[a, b] = d + c
                    heapq.heappush(heap, (d + c, a, b))

    def _cell(self, xy: Sequence[float]) -> tuple[int, int]:
        nx, ny = self.dist.shape
        return (
            min(nx - 1, max(0, int(xy[0] / self.cell))),
            min(ny - 1, max(0, int(xy[1] / self.cell))),
        )

    def length(self, xy: Sequence[float], goal_radius: float) -> float:
        """Path length from xy to the goal region's edge (straight-line if unreachable)."""
        d = float(self.dist[self._cell(xy)])
        return max(0.0, d - goal_radius) if math.isfinite(d) else float("nan")


def summarise(results: Sequence[Any], shortest: Sequence[float], dt: float) -> dict[str, Any]:
    """The metrics of one batch (docs/results-format.md), from TrialResults or
    anything with their success, outcome, steps, path_length_m, collisions and
    avoidance_steps (the suites' Trial records)."""
    n = len(results)
    succ = [r for r in results if r.success]
    k = len(succ)
    lo, hi = wilson(k, n)
    outcomes: dict[str, int] = {}
    for r in results:
        outcomes[r.outcome] = outcomes.get(r.outcome, 0) + 1
    steps = sum(r.steps for r in results)
    spl_terms = []
    for r, ell in zip(results, shortest, strict=True):
        if not math.isfinite(ell):
            continue
        spl_terms.append(ell / max(r.path_length_m, ell, 1e-9) if r.success else 0.0)
    return {
        "n": n,
        "successes": k,
        "success_rate": k / n if n else 0.0,
        "success_ci95": [lo, hi],
        "wrong_goal_rate": outcomes.get("wrong_goal", 0) / n if n else 0.0,
        "mean_time_to_goal_secs": (sum(r.steps for r in succ) * dt / k) if k else None,
        "collisions_per_trial": sum(r.collisions for r in results) / n if n else 0.0,
        "avoidance_share": sum(r.avoidance_steps for r in results) / steps if steps else 0.0,
        "spl": sum(spl_terms) / len(spl_terms) if spl_terms else 0.0,
        # Trials whose start has no free grid path to the goal are left out of SPL.
        "spl_trials": len(spl_terms),
        "outcomes": outcomes,
    }
