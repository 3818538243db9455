"""An animated replay of a trial: one self-contained HTML file (inline SVG, CSS and
JavaScript, nothing loaded from the network).

    psdm navigate model.psdm arena.toml --start 1,1,0 -o run.json --html replay.html
    psdm show run.json --html replay.html
    psdm show results.json --html replay.html --method predictive-h8-uniform --trajectory 0

It shows the robot's body and heading step by step, its sensors (the six
photoreceptors' and four IR receivers' directions, drawn as long as their
readings, the six tilted receptors' floor spots in the grey they read, the bump
switches that closed), the behaviour layer in charge, the motor command, and,
for a run of a saved navigator, what it recalled (the locations of highest
saliency, drawn where on the training routes they were learned, and the bank
estimates against the fused command) and a destination navigator's belief.
docs/visualisation.md describes how to read it.
"""

from __future__ import annotations

import html
import json
import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

import psdm
from psdm.atomic import write_atomic
from psdm.body import sensor_kinds
from psdm.jsonout import rounded
from psdm.render import frame_of, render_arena

BEHAVIOURS = ("navigation", "avoidance", "recovery")
_MARKER = re.compile(r"@(TITLE|SVG|DATA|CSS|JS)@")


#: How many locations of highest saliency a run's recall summary keeps per step.
RECALL_TOP = 5


def recall_summary(recall: dict[str, Any]) -> dict[str, Any]:
    """A run's recall summary from `Navigator.recall`, bounded per step: the
    RECALL_TOP saliencies and where those locations were learned, the weights and
    estimates of the terms equation 6 fused, and the fused command (JSON nulls
    for what does not exist: a location beyond those with saliency > 0, a term
    while the history fills)."""
    return {
        "k": int(recall["top"].shape[1]),
        "saliency": rounded(np.where(recall["top"] >= 0, recall["saliency"], np.nan), 5),
        "where": rounded(recall["where"], 3),
        "weights": rounded(recall["weights"], 4),
        "estimates": rounded(recall["estimates"], 4),
        "fused": rounded(recall["commands"], 5),
    }


def localised(result: Any) -> dict[str, Any]:
    """A graph navigator's trial's "estimates" (per step [x, y, heading], or None
    where it was not confident) and "plans" (per step the [x, y] points it aimed
    along, [] where lost), to the millimetre; {} for the other controllers. Takes a
    TrialResult or anything with its `estimates` and `plans`."""
    if getattr(result, "estimates", None) is None:
        return {}
    est = [None if not np.isfinite(e).all() else [round(float(v), 3) for v in e] for e in result.estimates]
    return {"estimates": est, "plans": [np.round(np.asarray(p), 3).tolist() for p in result.plans]}


def trial_trajectory(
    arena: psdm.Arena, result: psdm.TrialResult, navigator: psdm.Navigator | None = None
) -> dict[str, Any]:
    """A trial as the replay draws it: its poses, behaviours, motors and
    perceptions, a destination navigator's belief, and, given the navigator that
    drove it, what it recalled at each step (recomputed from the trial's own
    perceptions from an empty history, told the goal, as `psdm navigate` does)."""
    out: dict[str, Any] = {
        "poses": result.poses,
        "behaviours": result.behaviours,
        "motors": result.motors,
        "perceptions": result.perceptions,
    }
    if result.beliefs is not None and navigator is not None:
        out |= {"beliefs": rounded(result.beliefs, 4), "destinations": [n for n, _ in navigator.destinations]}
    out |= localised(result)
    if navigator is not None and result.steps:
        recall = navigator.recall(result.perceptions, goal=arena.goal_region(result.goal), k=RECALL_TOP)
        out["recall"] = recall_summary(recall)
    return out


def _rad(degrees: list[float]) -> list[float]:
    return [math.radians(d) for d in degrees]


def _common(arena: psdm.Arena, px_per_m: float) -> dict[str, Any]:
    """What every trial of a page shares: the frame, the time step, the body, its
    sensors (the mounts of those it has; none of the others) and the limits of
    its motor values."""
    cfg = arena.config
    x0, y1, s = frame_of(arena, px_per_m)
    kinds = sensor_kinds(arena)
    # Each seed sensor's mounts (its kind's name in robot.sensors), [] where the body has none.
    mounts = {"photo": "photo", "ir": "ir", "tilted": "tilted", "bump": "bumps"}
    angles = {n: _rad(cfg["sensors"][f"{n}_angles_deg"]) if kind in kinds else [] for n, kind in mounts.items()}
    bins = arena.scan_bin_angles
    angles["range"] = [] if bins is None else [float(a) for a in bins]
    return {
        "frame": {"x0": x0, "y1": y1, "s": s},
        "dt": cfg["robot"]["dt_secs"],
        "robot": {k: cfg["robot"][k] for k in ("length_m", "width_m", "body_offset_m")}
        | {k: cfg["sensors"][k] for k in ("photo_mount_radius_m", "tilted_reach_m")},
        "angles": angles,
        "limits": list(arena.motor_limits),
        # The two motor values' names and the second one's unit.
        "motor_names": ["v", "omega", "rad/s"] if arena.drive == "differential" else ["speed", "steering", "rad"],
        # The perception's groups (the arena's perception_layout): name, start, stop.
        "layout": [[name, start, stop] for name, start, stop, _ in arena.perception_layout],
    }


def trial_data(
    arena: psdm.Arena,
    trajectory: dict[str, Any],
    *,
    title: str,
    outcome: str | None = None,
    method: str | None = None,
    label: str | None = None,
) -> dict[str, Any]:
    """What the page animates of one trial, from a checked trajectory (poses
    (T + 1, 3), behaviours (T,), optionally motors, perceptions, recall, beliefs).
    `method` and `label` name it in the page's pickers."""
    poses = np.asarray(trajectory["poses"], dtype=float)
    steps = len(poses) - 1
    # The bump switches have no noise: each step's are its pose's.
    readings = [arena.sense(tuple(p)) for p in poses[:-1]]
    bumps = [int(sum(1 << i for i, b in enumerate(r.bump) if b)) for r in readings]
    perceptions = trajectory.get("perceptions")
    note = "as the robot read them (noise included)"
    if perceptions is None or np.shape(perceptions) != (steps, arena.perception_dim):
        # A results document keeps no readings: the noise-free readings at each pose.
        perceptions = [r.perception for r in readings]
        note = "recomputed without noise at each pose (the document keeps no readings)"
    return {
        "title": title,
        "outcome": outcome,
        "method": method,
        "label": label or title,
        "poses": rounded(poses, 4),
        "behaviours": [int(b) for b in np.asarray(trajectory["behaviours"])[:steps]],
        "motors": None if trajectory.get("motors") is None else rounded(trajectory["motors"], 5),
        "perceptions": rounded(perceptions, 5),
        "readings": note,
        "bumps": bumps,
        "recall": trajectory.get("recall"),
        "beliefs": trajectory.get("beliefs"),
        "destinations": trajectory.get("destinations"),
        "estimates": trajectory.get("estimates"),
        "plans": trajectory.get("plans"),
    }


@dataclass(frozen=True)
class Trial:
    """One trial of a replay page: its checked trajectory and how the page names it."""

    trajectory: dict[str, Any]
    title: str
    outcome: str | None = None
    method: str | None = None
    label: str | None = None


def replay_page(
    arena: psdm.Arena, trials: Sequence[Trial], *, title: str, initial: int = 0, px_per_m: float = 60.0
) -> str:
    """The replay page as text: one trial, or several with a picker of method and
    trial (a results document's kept trajectories), `initial` shown first."""
    if not trials:
        raise psdm.ParameterError("replay: no trajectories to replay")
    if not 0 <= initial < len(trials):
        raise psdm.ParameterError(f"replay: initial = {initial}: expected 0 to {len(trials) - 1}")
    data = _common(arena, px_per_m) | {
        "title": title,
        "initial": initial,
        "trials": [
            trial_data(arena, t.trajectory, title=t.title, outcome=t.outcome, method=t.method, label=t.label)
            for t in trials
        ],
    }
    # Every trial's path in a group of its own; the page shows the current one.
    drawn = [t.trajectory for t in trials]
    svg = render_arena(arena, trajectories=drawn, title=title, px_per_m=px_per_m, grouped=True).as_svg()
    # The data is inert JSON: with every <, > and & as a JSON escape, no name in it can
    # close the <script> element or open a comment, whatever it holds.
    payload = json.dumps(data, allow_nan=False, separators=(",", ":"))
    payload = payload.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    parts = {
        "TITLE": html.escape(title),
        "SVG": svg,
        "DATA": payload,
        "CSS": _asset("replay.css"),
        "JS": _asset("replay.js"),
    }
    # One pass over the template: a marker inside an inserted part (an arena named
    # "@DATA@") is text, never expanded.
    return _MARKER.sub(lambda m: parts[m.group(1)], _asset("page.html"))


def replay_html(arena: psdm.Arena, trajectory: dict[str, Any], *, title: str, outcome: str | None = None) -> str:
    """The replay page of one trial as text."""
    return replay_page(arena, [Trial(trajectory, title, outcome)], title=title)


def _asset(name: str) -> str:
    """The page, its style and its script, shipped in psdm/replay_assets."""
    return resources.files("psdm").joinpath("replay_assets", name).read_text(encoding="utf-8")


def write_replay(
    arena: psdm.Arena,
    trajectory: dict[str, Any] | psdm.TrialResult,
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
    outcome: str | None = None,
    navigator: psdm.Navigator | None = None,
) -> int:
    """Writes the replay of a trial atomically; returns its size in bytes.

    `trajectory` is a `psdm.TrialResult` (`psdm.write_replay(arena, res,
    "replay.html", navigator=nav)`: the title and outcome come from the trial,
    and with the navigator the page shows what it recalled) or a checked
    trajectory dict from a run or results document."""
    if isinstance(trajectory, psdm.TrialResult):
        res = trajectory
        ended = res.outcome + (f" at {res.reached}" if res.reached and res.reached != res.goal else "")
        title = title or f"{arena.name}: to {res.goal}, {ended} ({res.steps} steps)"
        outcome = outcome or ended
        trajectory = trial_trajectory(arena, res, navigator)
    elif navigator is not None:
        raise psdm.ParameterError("write_replay: navigator= goes with a TrialResult, not a trajectory dict")
    if title is None:
        raise psdm.ParameterError("write_replay: a trajectory dict needs title=")
    return write_replay_page(arena, [Trial(trajectory, title, outcome)], path, title=title)


def write_replay_page(
    arena: psdm.Arena, trials: Sequence[Trial], path: str | os.PathLike[str], *, title: str, initial: int = 0
) -> int:
    """Writes a replay page of several trials (`replay_page`) atomically; returns its size in bytes."""
    text = replay_page(arena, trials, title=title, initial=initial).encode()
    write_atomic(path, text)
    return len(text)
