"""Shortest free-space path lengths in an arena (the robot's clearance kept): what
SPL measures trials against, and what the Gymnasium environment's reward follows."""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence

import numpy as np

import psdm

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
