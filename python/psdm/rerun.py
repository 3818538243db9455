"""Rerun recordings of a run (`pip install predictive-sdm[rerun]`): the arena as static
entities, the robot's pose, every sensor reading, the motor command and the
behaviour layer on a `sim_time` timeline, in the arena's `world` frame in metres.

    psdm navigate model.psdm arena.toml --start 1,1,0 -o run.json --rerun run.rrd
    psdm show run.json --rerun run.rrd
    rerun run.rrd

`write_run(document, path)` takes a run document (`psdm navigate`'s run.json).
docs/ecosystem.md lists the entity paths.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import rerun as rr

import psdm
from psdm.atomic import write_atomic
from psdm.body import range_finder, sensor_kinds
from psdm.documents import arena_of, trajectory

_F64 = npt.NDArray[np.float64]


def perception_names(arena: psdm.Arena) -> list[str]:
    """The perception's values by name, `{group}_{i}` in the arena's layout (the
    seed's photo_0..5, tilted_0..5, ir_0..3; a scanner's range_0..)."""
    return [f"{name}_{i}" for name, start, stop, _ in arena.perception_layout for i in range(stop - start)]


BEHAVIOURS = ("navigation", "avoidance", "recovery")
_GREEN, _RED, _YELLOW, _PURPLE, _GREY = (40, 160, 40), (200, 60, 60), (250, 200, 30), (140, 60, 200), (70, 70, 80)


def _circle(x: float, y: float, r: float, n: int = 48) -> _F64:
    a = np.linspace(0, 2 * math.pi, n + 1)
    return np.stack([x + r * np.cos(a), y + r * np.sin(a)], axis=1)


def _static_arena(rec: rr.RecordingStream, arena: psdm.Arena, goal: tuple[float, float, float] | None) -> None:
    w, h = arena.size
    rec.log(
        "world",
        rr.TextDocument(
            f"Arena '{arena.name}', {w:g} x {h:g} m. Frame `world`: the arena's coordinates in metres, "
            "x to the right, y up, headings in radians from +x; `sim_time` is the trial's time."
        ),
        static=True,
    )
    walls = np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h], [0.0, 0.0]])
    rec.log("world/arena/walls", rr.LineStrips2D([walls], colors=[_GREY]), static=True)
    g = arena.floor_grey
    rec.log(
        "world/arena/floor",
        rr.Boxes2D(mins=[[0, 0]], sizes=[[w, h]], colors=[[round(255 * g)] * 3], draw_order=-10),
        static=True,
    )
    if arena.patches:
        mins = [[x0, y0] for (x0, y0, _, _), _ in arena.patches]
        sizes = [[x1 - x0, y1 - y0] for (x0, y0, x1, y1), _ in arena.patches]
        colors = [[round(255 * gr)] * 3 for _, gr in arena.patches]
        rec.log(
            "world/arena/floor_patches", rr.Boxes2D(mins=mins, sizes=sizes, colors=colors, draw_order=-9), static=True
        )
    if arena.obstacles:
        strips = [np.vstack([p, p[:1]]) for p in arena.obstacles]
        rec.log("world/arena/obstacles", rr.LineStrips2D(strips, colors=[_GREY]), static=True)
    if arena.light:
        lx, ly, li = arena.light
        rec.log(
            "world/arena/light",
            rr.Points2D([[lx, ly]], radii=[0.1], colors=[_YELLOW], labels=[f"light {li:g}"]),
            static=True,
        )
    if arena.beacons:
        pts = [[x, y] for x, y, _ in arena.beacons]
        rec.log("world/arena/beacons", rr.Points2D(pts, radii=[0.06], colors=[_PURPLE]), static=True)
    for name in arena.route_names:
        rec.log(
            f"world/arena/routes/{name}",
            rr.LineStrips2D([arena.waypoints(name)], labels=[f"route {name}"], colors=[[120, 120, 220]]),
            static=True,
        )
        gx, gy, gr = arena.goal(name)
        rec.log(f"world/arena/goals/{name}", rr.LineStrips2D([_circle(gx, gy, gr)], colors=[_RED]), static=True)
    if arena.home is not None:
        hx, hy, hr = arena.home
        rec.log("world/arena/goals/home", rr.LineStrips2D([_circle(hx, hy, hr)], colors=[_RED]), static=True)
    if goal is not None:
        rec.log("world/goal", rr.LineStrips2D([_circle(*goal)], colors=[_GREEN], labels=["goal"]), static=True)


def write_run(document: dict[str, Any], path: str | os.PathLike[str]) -> None:
    """Writes a run document (`psdm navigate`'s) as a Rerun recording (.rrd),
    atomically. The document must carry its perceptions (psdm 0.1 run files do)."""
    out = Path(path)
    if document.get("kind") != "run":
        raise psdm.ParameterError(f"{out}: a Rerun recording is made from a run document (psdm navigate's run.json)")
    arena = arena_of(document, "run")
    traj = trajectory(document.get("trajectory"), "run.trajectory")
    poses = traj["poses"]
    steps = len(poses) - 1
    P = np.asarray(traj.get("perceptions", []), dtype=float)
    M = np.asarray(traj.get("motors", []), dtype=float)
    n = arena.perception_dim
    if P.shape != (steps, n) or M.shape != (steps, 2):
        raise psdm.ParameterError(
            f"run.trajectory: a recording needs the perceptions (steps x {n}) and motors (steps x 2) of every step"
        )
    dt = float(arena.config["robot"]["dt_secs"])
    goal = _goal_of(arena, document.get("goal"))
    rec = rr.RecordingStream("psdm", recording_id=f"psdm-run-{document.get('seed')}")
    memory = rec.memory_recording()
    _static_arena(rec, arena, goal)
    _series(rec, arena, traj, P, M, dt)
    rec.flush()
    write_atomic(out, memory.drain_as_bytes())


def _goal_of(arena: psdm.Arena, goal: Any) -> tuple[float, float, float] | None:
    if not isinstance(goal, str):
        return None
    try:
        return arena.goal_region(goal)
    except psdm.ParameterError:
        return None


def _series(rec: rr.RecordingStream, arena: psdm.Arena, traj: dict[str, Any], P: _F64, M: _F64, dt: float) -> None:
    poses = traj["poses"]
    t_pose = np.arange(len(poses)) * dt
    at_pose = [rr.TimeColumn("sim_time", duration=t_pose)]
    t_step = t_pose[:-1]
    at_step = [rr.TimeColumn("sim_time", duration=t_step)]
    xy, heading = poses[:, :2], poses[:, 2]
    rec.send_columns("world/robot/position", at_pose, rr.Points2D.columns(positions=xy))
    arrow = 0.25 * np.stack([np.cos(heading), np.sin(heading)], axis=1)
    rec.send_columns("world/robot/heading", at_pose, rr.Arrows2D.columns(origins=xy, vectors=arrow))
    rec.send_columns(
        "world/robot/path", at_pose, rr.LineStrips2D.columns(strips=[poses[: i + 1, :2] for i in range(len(poses))])
    )
    for k, name in enumerate(("x_m", "y_m", "heading_rad")):
        rec.send_columns(f"robot/pose/{name}", at_pose, rr.Scalars.columns(scalars=poses[:, k]))
    for k, name in enumerate(perception_names(arena)):
        rec.send_columns(f"sensors/perception/{name}", at_step, rr.Scalars.columns(scalars=P[:, k]))
    if "bumps" in sensor_kinds(arena):
        # The bump switches have no noise: each step's are those of its pose.
        bumps = np.array([arena.sense(tuple(p)).bump for p in poses[:-1]], dtype=float).reshape(-1, 5)
        for k in range(5):
            rec.send_columns(f"sensors/bump/{k}", at_step, rr.Scalars.columns(scalars=bumps[:, k]))
    scanner, bins = range_finder(arena), arena.scan_bin_angles
    if scanner is not None and bins is not None:
        # The scanner's bins as a LaserScan-like point cloud in the world: each bin's
        # least range along its middle angle, from the body centre (no point where
        # the bin saw no return, at the max range).
        (start, stop) = next((a, b) for name, a, b, _ in arena.perception_layout if name == "range")
        R = P[:, start:stop]
        offset = float(arena.config["robot"]["body_offset_m"])
        cx = poses[:-1, 0] + offset * np.cos(heading[:-1])
        cy = poses[:-1, 1] + offset * np.sin(heading[:-1])
        a = heading[:-1, None] + np.asarray(bins)[None, :]
        pts = np.stack([cx[:, None] + R * np.cos(a), cy[:, None] + R * np.sin(a)], axis=2)
        hit = R < float(scanner["max_range_m"])
        clouds = [pts[i][hit[i]] for i in range(len(R))]
        rec.send_columns(
            "world/robot/scan",
            at_step,
            rr.Points2D.columns(positions=np.concatenate(clouds) if clouds else np.zeros((0, 2))).partition(
                [len(c) for c in clouds]
            ),
        )
    names = ("v_m_per_s", "omega_rad_per_s") if arena.drive == "differential" else ("speed_m_per_s", "steering_rad")
    rec.send_columns(f"motor/{names[0]}", at_step, rr.Scalars.columns(scalars=M[:, 0]))
    rec.send_columns(f"motor/{names[1]}", at_step, rr.Scalars.columns(scalars=M[:, 1]))
    beh = traj["behaviours"][: len(t_step)]
    rec.send_columns("behaviour/layer", at_step, rr.Scalars.columns(scalars=beh.astype(float)))
    changes = [i for i in range(len(beh)) if i == 0 or beh[i] != beh[i - 1]]
    if changes:
        rec.send_columns(
            "behaviour/log",
            [rr.TimeColumn("sim_time", duration=t_step[changes])],
            rr.TextLog.columns(text=[BEHAVIOURS[int(beh[i])] for i in changes]),
        )
    beliefs = traj.get("beliefs")
    if beliefs is not None:
        B = np.asarray(beliefs, dtype=float)
        for k, name in enumerate(traj.get("destinations", [])):
            rec.send_columns(
                f"belief/{name}",
                [rr.TimeColumn("sim_time", duration=t_pose[1 : len(B) + 1])],
                rr.Scalars.columns(scalars=B[:, k]),
            )
