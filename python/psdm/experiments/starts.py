"""Seeded start poses: near a route, anywhere, at a route's start (jittered), at a
route's start and kidnapped, and around a route's start (perturbed)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

import psdm
from psdm.experiments.protocol import PROTOCOL, Protocol


def _polyline(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    seg = np.diff(w, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    return seg, np.concatenate([[0.0], np.cumsum(lengths)])


def _point_on(w: np.ndarray, s: float) -> tuple[np.ndarray, float]:
    seg, cum = _polyline(w)
    i = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1))
    f = (s - cum[i]) / max(cum[i + 1] - cum[i], 1e-12)
    return w[i] + f * seg[i], math.atan2(seg[i][1], seg[i][0])


Pose = tuple[float, float, float]


def _sample(n: int, draw: Callable[[], Pose | None], failure: str) -> np.ndarray:
    """n poses from `draw` (None: rejected), giving up after 10,000 tries per pose."""
    out: list[Pose] = []
    for _ in range(10000 * n):
        if len(out) == n:
            break
        pose = draw()
        if pose is not None:
            out.append(pose)
    if len(out) < n:
        raise psdm.ParameterError(failure)
    return np.array(out)


def _free(arena: psdm.Arena, pose: tuple[float, float, float]) -> bool:
    w, h = arena.size
    return 0 < pose[0] < w and 0 < pose[1] < h and not arena.collides(pose)


def near_route(
    arena: psdm.Arena, n: int, rng: np.random.Generator, home: tuple[float, float], p: Protocol = PROTOCOL
) -> np.ndarray:
    """Within `near_route_lateral_m` of a training route (uniform in the disc around a
    point uniform along the route), at least `min_home_distance_m` from home, heading
    along the route within `near_route_heading_deg`."""
    names = arena.route_names

    def draw() -> Pose | None:
        w = arena.waypoints(names[int(rng.integers(len(names)))])
        _, cum = _polyline(w)
        xy, tangent = _point_on(w, float(rng.uniform(0, cum[-1])))
        a, r = rng.uniform(0, 2 * math.pi), p.near_route_lateral_m * math.sqrt(rng.uniform())
        x, y = xy[0] + r * math.cos(a), xy[1] + r * math.sin(a)
        heading = tangent + math.radians(rng.uniform(-p.near_route_heading_deg, p.near_route_heading_deg))
        pose = (x, y, math.atan2(math.sin(heading), math.cos(heading)))
        far = math.hypot(x - home[0], y - home[1]) >= p.min_home_distance_m
        return pose if far and _free(arena, pose) else None

    return _sample(n, draw, f"arena '{arena.name}': no room for {n} near-route start poses")


def anywhere(
    arena: psdm.Arena, n: int, rng: np.random.Generator, home: tuple[float, float], p: Protocol = PROTOCOL
) -> np.ndarray:
    """Any free pose at least `min_home_distance_m` from home, any heading."""
    w, h = arena.size

    def draw() -> Pose | None:
        pose = (float(rng.uniform(0, w)), float(rng.uniform(0, h)), float(rng.uniform(-math.pi, math.pi)))
        far = math.hypot(pose[0] - home[0], pose[1] - home[1]) >= p.min_home_distance_m
        return pose if far and _free(arena, pose) else None

    return _sample(n, draw, f"arena '{arena.name}': no room for {n} start poses")


def kidnapped(
    arena: psdm.Arena, route: str, n: int, rng: np.random.Generator, steps: int, p: Protocol = PROTOCOL
) -> tuple[np.ndarray, np.ndarray]:
    """From the route's start (jittered), carried to an `anywhere` pose (for the
    route's goal) after a uniform fraction `kidnap_after` of `steps`, the route's
    demonstrated duration. Returns the starts (N, 3) and the kidnappings (N, 4):
    step, x, y, heading."""
    poses = route_start(arena, route, n, rng, p)
    gx, gy, _ = arena.goal_region(route)
    to = anywhere(arena, n, rng, (gx, gy), p)
    lo, hi = p.kidnap_after
    at = np.maximum(1, np.round(rng.uniform(lo, hi, n) * steps))
    return poses, np.column_stack([at, to])


def route_start(arena: psdm.Arena, route: str, n: int, rng: np.random.Generator, p: Protocol = PROTOCOL) -> np.ndarray:
    """The route's start pose, jittered by up to `start_jitter_m` and `start_jitter_deg`
    (the heading kept in (-pi, pi])."""
    x, y, h = arena.start_pose(route)

    def draw() -> Pose | None:
        at = (
            x + float(rng.uniform(-p.start_jitter_m, p.start_jitter_m)),
            y + float(rng.uniform(-p.start_jitter_m, p.start_jitter_m)),
        )
        heading = h + math.radians(float(rng.uniform(-p.start_jitter_deg, p.start_jitter_deg)))
        # A turn's worth off only when past pi: a heading already in range stays as drawn.
        heading += 2 * math.pi if heading <= -math.pi else -2 * math.pi if heading > math.pi else 0.0
        pose = (*at, heading)
        return pose if _free(arena, pose) else None

    return _sample(n, draw, f"route '{route}': its start is not free for the robot")


def perturbed_start(
    arena: psdm.Arena, route: str, n: int, rng: np.random.Generator, p: Protocol = PROTOCOL
) -> np.ndarray:
    """Around the route's start: uniform in the disc of `one_one_lateral_m`, heading
    along the route within `one_one_heading_deg`."""
    x, y, h = arena.start_pose(route)

    def draw() -> Pose | None:
        a, r = rng.uniform(0, 2 * math.pi), p.one_one_lateral_m * math.sqrt(rng.uniform())
        heading = h + math.radians(rng.uniform(-p.one_one_heading_deg, p.one_one_heading_deg))
        pose = (x + r * math.cos(a), y + r * math.sin(a), math.atan2(math.sin(heading), math.cos(heading)))
        return pose if _free(arena, pose) else None

    return _sample(n, draw, f"route '{route}': no room for {n} perturbed start poses")
