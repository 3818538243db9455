"""Seeded start poses in an arena: near a route, anywhere, at a route's start
(jittered), at a route's start and kidnapped, and around a route's start
(perturbed). The defaults are the evaluation protocol's (`psdm.experiments.Protocol`
takes its start-pose numbers from here); the Gymnasium environment draws its
starts with them too."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

import psdm

#: Near a route: within this distance of it, heading along it within this angle.
NEAR_ROUTE_LATERAL_M = 1.0
NEAR_ROUTE_HEADING_DEG = 30.0
#: Anywhere (and near a route): at least this far from the goal.
MIN_GOAL_DISTANCE_M = 2.0
#: A route's start: jittered by up to this much, each way.
START_JITTER_M = 0.15
START_JITTER_DEG = 10.0
#: Kidnapped: carried away after this fraction of the route's duration (uniform).
KIDNAP_AFTER = (0.2, 0.6)
#: Around a route's start: in the disc of this radius, heading within this angle.
PERTURBED_LATERAL_M = 0.5
PERTURBED_HEADING_DEG = 30.0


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
    arena: psdm.Arena,
    n: int,
    rng: np.random.Generator,
    home: tuple[float, float],
    *,
    lateral_m: float = NEAR_ROUTE_LATERAL_M,
    heading_deg: float = NEAR_ROUTE_HEADING_DEG,
    min_distance_m: float = MIN_GOAL_DISTANCE_M,
) -> np.ndarray:
    """Within `lateral_m` of a training route (uniform in the disc around a point
    uniform along the route), at least `min_distance_m` from home, heading along the
    route within `heading_deg`."""
    names = arena.route_names

    def draw() -> Pose | None:
        w = arena.waypoints(names[int(rng.integers(len(names)))])
        _, cum = _polyline(w)
        xy, tangent = _point_on(w, float(rng.uniform(0, cum[-1])))
        a, r = rng.uniform(0, 2 * math.pi), lateral_m * math.sqrt(rng.uniform())
        x, y = xy[0] + r * math.cos(a), xy[1] + r * math.sin(a)
        heading = tangent + math.radians(rng.uniform(-heading_deg, heading_deg))
        pose = (x, y, math.atan2(math.sin(heading), math.cos(heading)))
        far = math.hypot(x - home[0], y - home[1]) >= min_distance_m
        return pose if far and _free(arena, pose) else None

    return _sample(n, draw, f"arena '{arena.name}': no room for {n} near-route start poses")


def anywhere(
    arena: psdm.Arena,
    n: int,
    rng: np.random.Generator,
    home: tuple[float, float],
    *,
    min_distance_m: float = MIN_GOAL_DISTANCE_M,
) -> np.ndarray:
    """Any free pose at least `min_distance_m` from home (the goal), any heading."""
    w, h = arena.size

    def draw() -> Pose | None:
        pose = (float(rng.uniform(0, w)), float(rng.uniform(0, h)), float(rng.uniform(-math.pi, math.pi)))
        far = math.hypot(pose[0] - home[0], pose[1] - home[1]) >= min_distance_m
        return pose if far and _free(arena, pose) else None

    return _sample(n, draw, f"arena '{arena.name}': no room for {n} start poses")


def kidnapped(
    arena: psdm.Arena,
    route: str,
    n: int,
    rng: np.random.Generator,
    steps: int,
    *,
    after: tuple[float, float] = KIDNAP_AFTER,
    jitter_m: float = START_JITTER_M,
    jitter_deg: float = START_JITTER_DEG,
    min_distance_m: float = MIN_GOAL_DISTANCE_M,
) -> tuple[np.ndarray, np.ndarray]:
    """From the route's start (jittered), carried to an `anywhere` pose (for the
    route's goal) after a uniform fraction `after` of `steps`, the route's
    demonstrated duration. Returns the starts (N, 3) and the kidnappings (N, 4):
    step, x, y, heading."""
    poses = route_start(arena, route, n, rng, jitter_m=jitter_m, jitter_deg=jitter_deg)
    gx, gy, _ = arena.goal_region(route)
    to = anywhere(arena, n, rng, (gx, gy), min_distance_m=min_distance_m)
    lo, hi = after
    at = np.maximum(1, np.round(rng.uniform(lo, hi, n) * steps))
    return poses, np.column_stack([at, to])


def route_start(
    arena: psdm.Arena,
    route: str,
    n: int,
    rng: np.random.Generator,
    *,
    jitter_m: float = START_JITTER_M,
    jitter_deg: float = START_JITTER_DEG,
) -> np.ndarray:
    """The route's start pose, jittered by up to `jitter_m` and `jitter_deg` (the
    heading kept in (-pi, pi])."""
    x, y, h = arena.start_pose(route)

    def draw() -> Pose | None:
        at = (
            x + float(rng.uniform(-jitter_m, jitter_m)),
            y + float(rng.uniform(-jitter_m, jitter_m)),
        )
        heading = h + math.radians(float(rng.uniform(-jitter_deg, jitter_deg)))
        # A turn's worth off only when past pi: a heading already in range stays as drawn.
        heading += 2 * math.pi if heading <= -math.pi else -2 * math.pi if heading > math.pi else 0.0
        pose = (*at, heading)
        return pose if _free(arena, pose) else None

    return _sample(n, draw, f"route '{route}': its start is not free for the robot")


def perturbed_start(
    arena: psdm.Arena,
    route: str,
    n: int,
    rng: np.random.Generator,
    *,
    lateral_m: float = PERTURBED_LATERAL_M,
    heading_deg: float = PERTURBED_HEADING_DEG,
) -> np.ndarray:
    """Around the route's start: uniform in the disc of `lateral_m`, heading along the
    route within `heading_deg`."""
    x, y, h = arena.start_pose(route)

    def draw() -> Pose | None:
        a, r = rng.uniform(0, 2 * math.pi), lateral_m * math.sqrt(rng.uniform())
        heading = h + math.radians(rng.uniform(-heading_deg, heading_deg))
        pose = (x + r * math.cos(a), y + r * math.sin(a), math.atan2(math.sin(heading), math.cos(heading)))
        return pose if _free(arena, pose) else None

    return _sample(n, draw, f"route '{route}': no room for {n} perturbed start poses")
