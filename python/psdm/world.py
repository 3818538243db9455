"""The world: arenas (docs/arena-format.md), the readings of the robot's sensors
at a pose, and demonstrations (teleoperation logs). ``Arena`` is a face over a
native handle; ``Readings`` and ``Demonstration`` are read-only arrays."""

from __future__ import annotations

import copy
import os
from typing import Any, Literal, TypeAlias

import numpy as np
import numpy.typing as npt

from psdm import _psdm
from psdm._psdm import DimensionError

_Floats: TypeAlias = npt.ArrayLike
_F64: TypeAlias = npt.NDArray[np.float64]
_Path: TypeAlias = str | os.PathLike[str]
Layout: TypeAlias = list[tuple[str, int, int, str]]
Drive: TypeAlias = Literal["ackermann", "differential"]


class Readings:
    """The readings of one pose: bump (5,), photo (6,), tilted (6,), ir (4,), ranges
    (beams,), contact, and the perception in the body's layout."""

    __slots__ = ("_d",)

    def __init__(self, arrays: dict[str, Any]) -> None:
        self._d = arrays

    @property
    def bump(self) -> npt.NDArray[np.bool_]:
        """The five bump switches (5,), closed = True."""
        return self._d["bump"]  # type: ignore[no-any-return]

    @property
    def photo(self) -> _F64:
        """Light intensity at the six horizontal photoreceptors (6,), m^-2."""
        return self._d["photo"]  # type: ignore[no-any-return]

    @property
    def tilted(self) -> _F64:
        """Grey level seen by the six tilted receptors (6,), or the obstacle value."""
        return self._d["tilted"]  # type: ignore[no-any-return]

    @property
    def ir(self) -> _F64:
        """Summed beacon intensity at the four infrared receivers (4,), m^-2."""
        return self._d["ir"]  # type: ignore[no-any-return]

    @property
    def ranges(self) -> _F64:
        """The range finder's beams (beams,), m; empty without one."""
        return self._d["ranges"]  # type: ignore[no-any-return]

    @property
    def contact(self) -> float | None:
        """For a body without bump switches: the direction (rad from the heading) where
        the body touches a wall or an obstacle, or None."""
        return self._d["contact"]  # type: ignore[no-any-return]

    @property
    def perception(self) -> _F64:
        """The values the memory sees, in the body's layout (the seed's 16:
        log-compressed photo and IR, tilted greys)."""
        return self._d["perception"]  # type: ignore[no-any-return]

    def __repr__(self) -> str:
        return f"Readings(perception={self.perception!r})"


def _readonly(a: Any) -> Any:
    if a is not None:
        a.flags.writeable = False
    return a


class Demonstration:
    """A demonstration (teleoperation log): time (T,), pose (T, 3), perception (T, n)
    in its layout, motor (T, 2) as its drive says: (speed m/s, steering rad) or
    (v m/s, omega rad/s).

    Built from arrays (a log recorded elsewhere, on a real robot say), `pose` and
    `time` default to zeros and 0, dt, 2 dt, ... with dt = 1; `layout` (default:
    the seed's for 16 values, else one group) names the perception's values,
    `drive` what the motor's are; `scans` are a range finder's raw beams (T, beams).
    """

    __slots__ = ("_d", "_route", "_reached_goal", "_collisions", "_scans")

    def __init__(
        self,
        perception: _Floats,
        motor: _Floats,
        *,
        pose: _Floats | None = None,
        time: _Floats | None = None,
        route: str | None = None,
        layout: Layout | None = None,
        drive: Drive = "ackermann",
        scans: _Floats | None = None,
    ) -> None:
        d = _psdm.demonstration_arrays(perception, motor, pose, time, layout, drive)
        if scans is not None:
            s = np.array(scans, dtype=np.float64)
            if s.ndim != 2:
                raise DimensionError(f"scans: expected 2 dimensions ending in [], got shape {s.shape}")
            if len(s) != len(d["time"]):
                raise DimensionError(
                    f"demonstration: scans has {len(s)} rows, perception {len(d['time'])}; they must agree"
                )
            scans = _readonly(s)
        self._set(d, route, None, None, scans)

    def _set(
        self, d: dict[str, Any], route: str | None, reached: bool | None, collisions: int | None, scans: Any
    ) -> None:
        self._d, self._route, self._reached_goal, self._collisions, self._scans = d, route, reached, collisions, scans

    @classmethod
    def _of(cls, d: dict[str, Any], route: str | None = None) -> Demonstration:
        """A demonstration of arrays the simulator checked (a recording, a parsed log)."""
        out = object.__new__(cls)
        out._set(d, route, d.pop("reached_goal", None), d.pop("collisions", None), d.pop("scans", None))
        return out

    @staticmethod
    def from_csv(text: str, origin: str = "<string>") -> Demonstration:
        """Parses a CSV log; `origin` (a path) names it in errors."""
        return Demonstration._of(_psdm.demonstration_from_csv(text, origin))

    def to_csv(self) -> str:
        """The CSV text of the log (columns in docs/simulator.md; floats round-trip exactly)."""
        d = self._d
        return _psdm.demonstration_csv(d["perception"], d["motor"], d["pose"], d["time"], d["layout"], d["drive"])

    @staticmethod
    def csv_columns(layout: Layout | None = None, drive: Drive = "ackermann") -> list[str]:
        """The CSV column names of a body (default: the seed's car)."""
        return _psdm.csv_columns(layout, drive)

    @property
    def layout(self) -> Layout:
        """The perception's layout: (name, start, stop, unit) per group."""
        return list(self._d["layout"])

    @property
    def drive(self) -> Drive:
        """ "ackermann" (speed, steering) or "differential" (v, omega)."""
        return self._d["drive"]  # type: ignore[no-any-return]

    @property
    def time(self) -> _F64:
        """Seconds since the start (T,)."""
        return self._d["time"]  # type: ignore[no-any-return]

    @property
    def pose(self) -> _F64:
        """Poses (T, 3): x, y (m) and heading (rad) of the rear axle."""
        return self._d["pose"]  # type: ignore[no-any-return]

    @property
    def perception(self) -> _F64:
        """Perceptions (T, n), as the memory sees them."""
        return self._d["perception"]  # type: ignore[no-any-return]

    @property
    def motor(self) -> _F64:
        """Motor commands (T, 2): speed (m/s) and steering (rad), or v (m/s) and omega (rad/s)."""
        return self._d["motor"]  # type: ignore[no-any-return]

    @property
    def scans(self) -> _F64 | None:
        """A range finder's raw beams (T, beams), m, where known (a recording's or a
        bag's; a log keeps only the perception's bins); None otherwise."""
        return self._scans  # type: ignore[no-any-return]

    @property
    def route(self) -> str | None:
        """The route the teacher drove, if recorded in an arena."""
        return self._route

    @property
    def reached_goal(self) -> bool | None:
        """Whether the teacher reached the goal (recorded logs only)."""
        return self._reached_goal

    @property
    def collisions(self) -> int | None:
        """Steps at which the teacher's motion was blocked (recorded logs only)."""
        return self._collisions

    def __len__(self) -> int:
        return len(self._d["time"])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Demonstration):
            return False
        a, b = self._d, other._d
        arrays = ("time", "pose", "perception", "motor")
        return (
            a["layout"] == b["layout"] and a["drive"] == b["drive"] and all(np.array_equal(a[k], b[k]) for k in arrays)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"Demonstration(steps={len(self)}, route={self._route!r})"

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        d = self._d
        body = {"layout": d["layout"], "drive": d["drive"], "scans": self._scans}
        return _unpickle_demonstration, (d["perception"], d["motor"], d["pose"], d["time"], self._route, body)


def _unpickle_demonstration(
    perception: Any, motor: Any, pose: Any, time: Any, route: str | None, body: dict[str, Any] | None = None
) -> Demonstration:
    b = body or {}
    layout, drive, scans = b.get("layout"), b.get("drive", "ackermann"), b.get("scans")
    return Demonstration(perception, motor, pose=pose, time=time, route=route, layout=layout, drive=drive, scans=scans)


_Pose: TypeAlias = npt.ArrayLike


class Arena:
    """An arena (docs/arena-format.md): walls, floor, light, beacons, obstacles, routes, home."""

    __slots__ = ("_native", "_info")

    def __init__(self, handle: Any) -> None:
        """Wraps a native arena; use `Arena.load` or `Arena.from_toml`."""
        if not isinstance(handle, _psdm.Arena):
            raise TypeError("Arena(...): use Arena.load(path) or Arena.from_toml(text)")
        self._native = handle
        self._info: dict[str, Any] = handle.info()

    @staticmethod
    def load(path: _Path) -> Arena:
        """Reads and validates an arena TOML file."""
        return Arena(_psdm.Arena.load(os.fspath(path)))

    @staticmethod
    def from_toml(text: str, origin: str = "<string>") -> Arena:
        """Parses an arena from TOML text; `origin` names it in errors."""
        return Arena(_psdm.Arena.from_toml(text, origin))

    @property
    def name(self) -> str:
        """The arena's name from its file."""
        return self._info["name"]  # type: ignore[no-any-return]

    @property
    def size(self) -> tuple[float, float]:
        """(width, height) in metres."""
        return self._info["size"]  # type: ignore[no-any-return]

    @property
    def floor_grey(self) -> float:
        """The floor's base grey level (patches may differ)."""
        return self._info["floor_grey"]  # type: ignore[no-any-return]

    @property
    def patches(self) -> list[tuple[tuple[float, float, float, float], float]]:
        """Floor patches as ((x_min, y_min, x_max, y_max), grey)."""
        return list(self._info["patches"])

    @property
    def light(self) -> tuple[float, float, float] | None:
        """(x, y, intensity) of the light; None in an arena without one."""
        return self._info["light"]  # type: ignore[no-any-return]

    @property
    def beacons(self) -> list[tuple[float, float, float]]:
        """(x, y, intensity) of each beacon."""
        return list(self._info["beacons"])

    @property
    def obstacles(self) -> list[_F64]:
        """Each obstacle as a (V, 2) array of its vertices."""
        return list(self._info["obstacles"])

    @property
    def route_names(self) -> list[str]:
        """Route names, in file order."""
        return list(self._info["route_names"])

    @property
    def home(self) -> tuple[float, float, float] | None:
        """(x, y, radius) of the home, or None."""
        return self._info["home"]  # type: ignore[no-any-return]

    @property
    def perception_layout(self) -> Layout:
        """The robot's perception layout: (name, start, stop, unit) per group, in order."""
        return list(self._info["perception_layout"])

    @property
    def perception_dim(self) -> int:
        """The values of the robot's perception."""
        return self._info["perception_dim"]  # type: ignore[no-any-return]

    @property
    def drive(self) -> Drive:
        """The robot's drive: "ackermann" (speed m/s, steering rad) or
        "differential" (v m/s, omega rad/s)."""
        return self._info["drive"]  # type: ignore[no-any-return]

    @property
    def motor_limits(self) -> tuple[float, float]:
        """The motor commands' limits: (max |speed| m/s, max |steering| rad or |omega| rad/s)."""
        return self._info["motor_limits"]  # type: ignore[no-any-return]

    @property
    def scan_angles(self) -> _F64 | None:
        """The range finder's beam angles (rad from the heading), or None."""
        return self._info["scan_angles"]  # type: ignore[no-any-return]

    @property
    def scan_bin_angles(self) -> _F64 | None:
        """The angle at the middle of each of the range finder's bins (rad from the
        heading), in perception order, or None."""
        return self._info["scan_bin_angles"]  # type: ignore[no-any-return]

    @property
    def config(self) -> dict[str, dict[str, Any]]:
        """The [robot], [sensors], [behaviours] and [trial] parameters in force, as dicts."""
        return copy.deepcopy(self._info["config"])  # type: ignore[no-any-return]

    def rival_goals(self, goal: str | None = None) -> list[str]:
        """The goals that end a trial toward `goal` (default "home") as a wrong goal:
        every other route's when `goal` is a route, none toward home."""
        return self._native.rival_goals(goal)

    def waypoints(self, route: str) -> _F64:
        """The waypoints (W, 2) of a route."""
        return self._native.waypoints(route)  # type: ignore[no-any-return]

    def goal(self, route: str) -> tuple[float, float, float]:
        """(x, y, radius) of a route's goal region."""
        return self._native.goal(route)

    def goal_region(self, name: str) -> tuple[float, float, float]:
        """(x, y, radius) of a goal by name: "home" or a route's name."""
        return self._native.goal_region(name)

    def start_pose(self, route: str) -> tuple[float, float, float]:
        """The teacher's start pose (x, y, heading) of a route."""
        return self._native.start_pose(route)

    def floor_at(self, x: float, y: float) -> float:
        """The floor's grey level at a point."""
        return self._native.floor_at(x, y)

    def collides(self, pose: _Pose) -> bool:
        """Whether the robot's body at `pose` overlaps a wall or an obstacle."""
        return self._native.collides(pose)

    def in_obstacle(self, x: float, y: float) -> bool:
        """Whether a point lies inside an obstacle."""
        return self._native.in_obstacle(x, y)

    def perceive_scans(self, scans: _Floats) -> _F64:
        """The perception of raw scans (T, beams) as this robot's range finder makes
        it (T, bins): +inf (no return) reads max_range_m, -inf min_range_m, then
        clamped, rounded to float32 as a LaserScan carries it, and binned to the
        least range; a NaN range or a scan of another beam count is an error."""
        return self._native.perceive_scans(scans)  # type: ignore[no-any-return]

    def sense(self, pose: _Pose, *, noise: bool = False, seed: int = 0) -> Readings:
        """The raw readings of one pose; with `noise`, the configured noise drawn from `seed`."""
        return Readings(self._native.sense(pose, noise, seed))

    def record(
        self,
        route: str,
        *,
        start: _Pose | None = None,
        noise: bool = False,
        seed: int = 0,
        max_steps: int | None = None,
    ) -> Demonstration:
        """The teacher drives `route` (from `start`, default the route's start pose):
        the teleoperation log (a Demonstration)."""
        return Demonstration._of(self._native.record(route, start, noise, seed, max_steps), route)

    def __repr__(self) -> str:
        i = self._info
        w, h = i["size"]
        return (
            f"Arena(name={i['name']!r}, size=({w}, {h}), obstacles={len(i['obstacles'])}, routes={i['route_names']!r})"
        )
