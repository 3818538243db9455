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
from importlib import resources
from typing import Any

import numpy as np

import psdm
from psdm.atomic import write_atomic
from psdm.jsonout import rounded
from psdm.render import frame_of, render_arena

BEHAVIOURS = ("navigation", "avoidance", "recovery")
_MARKER = re.compile(r"@(TITLE|SVG|DATA|CSS|JS)@")


def _rad(degrees: list[float]) -> list[float]:
    return [math.radians(d) for d in degrees]


def replay_data(
    arena: psdm.Arena,
    trajectory: dict[str, Any],
    *,
    title: str,
    outcome: str | None = None,
    px_per_m: float = 60.0,
) -> dict[str, Any]:
    """What the page animates, from a checked trajectory (poses (T + 1, 3),
    behaviours (T,), optionally motors, perceptions, recall, beliefs)."""
    poses = np.asarray(trajectory["poses"], dtype=float)
    steps = len(poses) - 1
    # The bump switches have no noise: each step's are its pose's.
    readings = [arena.sense(tuple(p)) for p in poses[:-1]]
    bumps = [int(sum(1 << i for i, b in enumerate(r.bump) if b)) for r in readings]
    perceptions = trajectory.get("perceptions")
    note = "as the robot read them (noise included)"
    if perceptions is None or np.shape(perceptions) != (steps, 16):
        # A results document keeps no readings: the noise-free readings at each pose.
        perceptions = [r.perception for r in readings]
        note = "recomputed without noise at each pose (the document keeps no readings)"
    cfg = arena.config
    x0, y1, s = frame_of(arena, px_per_m)
    data: dict[str, Any] = {
        "title": title,
        "outcome": outcome,
        "frame": {"x0": x0, "y1": y1, "s": s},
        "dt": cfg["robot"]["dt_secs"],
        "robot": {k: cfg["robot"][k] for k in ("length_m", "width_m", "body_offset_m")}
        | {k: cfg["sensors"][k] for k in ("photo_mount_radius_m", "tilted_reach_m")},
        "angles": {
            "photo": _rad(cfg["sensors"]["photo_angles_deg"]),
            "ir": _rad(cfg["sensors"]["ir_angles_deg"]),
            "tilted": _rad(cfg["sensors"]["tilted_angles_deg"]),
            "bump": _rad(cfg["sensors"]["bump_angles_deg"]),
        },
        "poses": rounded(poses, 4),
        "behaviours": [int(b) for b in np.asarray(trajectory["behaviours"])[:steps]],
        "motors": None if trajectory.get("motors") is None else rounded(trajectory["motors"], 5),
        "perceptions": rounded(perceptions, 5),
        "readings": note,
        "bumps": bumps,
        "recall": trajectory.get("recall"),
        "beliefs": trajectory.get("beliefs"),
        "destinations": trajectory.get("destinations"),
    }
    return data


def replay_html(arena: psdm.Arena, trajectory: dict[str, Any], *, title: str, outcome: str | None = None) -> str:
    """The replay page as text."""
    data = replay_data(arena, trajectory, title=title, outcome=outcome)
    svg = render_arena(arena, trajectories=[trajectory], title=title).as_svg()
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


def _asset(name: str) -> str:
    """The page, its style and its script, shipped in psdm/replay_assets."""
    return resources.files("psdm").joinpath("replay_assets", name).read_text(encoding="utf-8")


def write_replay(arena: psdm.Arena, trajectory: dict[str, Any], path: str | os.PathLike[str], **kw: Any) -> int:
    """Writes the replay atomically; returns its size in bytes."""
    text = replay_html(arena, trajectory, **kw).encode()
    write_atomic(path, text)
    return len(text)
