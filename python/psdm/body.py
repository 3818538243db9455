"""What an arena's robot carries, read from its `[robot]` table (`Arena.config`):
the kinds of its sensors and its range finder's settings (docs/arena-format.md,
"Bodies"). The figures, the Gymnasium spaces, Rerun and the bags ask here."""

from __future__ import annotations

from typing import Any

from psdm.world import Arena


def sensor_kinds(arena: Arena) -> set[str]:
    """The kinds of the robot's sensors: "bumps", "photo", "tilted", "ir", "range"."""
    return {str(s["kind"]) for s in arena.config["robot"]["sensors"]}


def range_finder(arena: Arena) -> dict[str, Any] | None:
    """The robot's range finder's settings (beams, fov_deg, min_range_m,
    max_range_m, noise_m, bins), or None for a body without one."""
    return next((s for s in arena.config["robot"]["sensors"] if s["kind"] == "range"), None)


def range_only(layout: Any) -> bool:
    """Whether a perception layout ((name, start, stop, unit) groups) is a range
    finder's bins and nothing else."""
    return [g[0] for g in layout] == ["range"]
