"""Trials: a controller drives the robot from a start until it reaches its goal,
another goal, or runs out of steps (docs/simulator.md). ``run_trials`` runs a
batch natively and in parallel; ``Episode`` runs one a step at a time;
``TrialResult`` is the record of one, read-only arrays and metrics."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any, Literal, TypeAlias

import numpy as np
import numpy.typing as npt

from psdm import _psdm
from psdm.memories import NearestNeighbour, PredictiveSDM, SelfOrganizingSDM
from psdm.navigation import Navigator
from psdm.world import Arena, Readings

_Floats: TypeAlias = npt.ArrayLike
_F64: TypeAlias = npt.NDArray[np.float64]
_Pose: TypeAlias = npt.ArrayLike
Goal: TypeAlias = str | tuple[float, float, float] | Sequence[float]
Outcome: TypeAlias = Literal["success", "wrong_goal", "timeout", "collisions", "stuck"]
_METRICS = (
    "outcome",
    "reached",
    "goal",
    "seed",
    "steps",
    "time_secs",
    "path_length_m",
    "collisions",
    "avoidance_steps",
    "recovery_steps",
    "final_distance_m",
)


class Teacher:
    """The teacher (pure pursuit along a route) as a trial controller."""

    __slots__ = ("_native",)

    def __init__(self, arena: Arena, route: str) -> None:
        self._native = _psdm.Teacher(arena._native, route)


Controller: TypeAlias = (
    Teacher | Navigator | SelfOrganizingSDM | PredictiveSDM | NearestNeighbour | Callable[[_F64, _F64], Any]
)


def _controller(c: Any) -> Any:
    """The native handle of a controller; a Python callable as it is."""
    return c._native if isinstance(c, Teacher | Navigator | SelfOrganizingSDM | PredictiveSDM | NearestNeighbour) else c


class TrialResult:
    """The record of one trial."""

    __slots__ = ("_d", "_plans")

    def __init__(self, record: dict[str, Any]) -> None:
        self._d = record
        self._plans: list[_F64] | None = None

    @property
    def outcome(self) -> Outcome:
        """ "success", "wrong_goal", "timeout", "collisions" or "stuck"."""
        return self._d["outcome"]  # type: ignore[no-any-return]

    @property
    def reached(self) -> str | None:
        """The other goal reached first, for a wrong goal."""
        return self._d["reached"]  # type: ignore[no-any-return]

    @property
    def goal(self) -> str:
        """The goal the trial sought: "home", a route name or "(x, y)"."""
        return self._d["goal"]  # type: ignore[no-any-return]

    @property
    def seed(self) -> int | None:
        """The noise seed of the trial (None: noise-free)."""
        return self._d["seed"]  # type: ignore[no-any-return]

    @property
    def success(self) -> bool:
        """Whether the trial ended in its goal."""
        return self.outcome == "success"

    @property
    def poses(self) -> _F64:
        """Poses (steps + 1, 3): before every step, and the last."""
        return self._d["poses"]  # type: ignore[no-any-return]

    @property
    def perceptions(self) -> _F64:
        """Perceptions (T, n) along the trial in the body's layout, as the memory saw them."""
        return self._d["perceptions"]  # type: ignore[no-any-return]

    @property
    def motors(self) -> _F64:
        """Executed commands (steps, 2)."""
        return self._d["motors"]  # type: ignore[no-any-return]

    @property
    def beliefs(self) -> _F64 | None:
        """The navigator's belief over its destinations after each step (steps, G);
        None for controllers without one (docs/memories.md)."""
        return self._d.get("beliefs")

    @property
    def estimates(self) -> _F64 | None:
        """Where the graph navigator believed it was at each step, (steps, 3) (x, y,
        heading; NaN where it was not confident); None for the other controllers."""
        return self._d.get("estimates")

    @property
    def plans(self) -> list[_F64] | None:
        """The graph navigator's plan at each step: one (K, 2) array of the points it
        aims along (K = 0: lost); None for the other controllers."""
        if "plan_points" not in self._d:
            return None
        if self._plans is None:
            points, offsets = self._d["plan_points"], self._d["plan_offsets"]
            self._plans = [points[a:b] for a, b in zip(offsets[:-1], offsets[1:], strict=True)]
        return list(self._plans)

    @property
    def behaviours(self) -> npt.NDArray[np.uint8]:
        """The behaviour in control per step: 0 navigation, 1 avoidance, 2 recovery."""
        return self._d["behaviours"]  # type: ignore[no-any-return]

    @property
    def steps(self) -> int:
        """Steps taken."""
        return self._d["steps"]  # type: ignore[no-any-return]

    @property
    def time_secs(self) -> float:
        """Simulated seconds taken."""
        return self._d["time_secs"]  # type: ignore[no-any-return]

    @property
    def path_length_m(self) -> float:
        """Length of the path driven, m."""
        return self._d["path_length_m"]  # type: ignore[no-any-return]

    @property
    def collisions(self) -> int:
        """Steps that ended blocked by a wall or an obstacle."""
        return self._d["collisions"]  # type: ignore[no-any-return]

    @property
    def avoidance_steps(self) -> int:
        """Steps in which the obstacle-avoidance layer was in charge."""
        return self._d["avoidance_steps"]  # type: ignore[no-any-return]

    @property
    def recovery_steps(self) -> int:
        """Steps in which the collision-recovery layer was in charge."""
        return self._d["recovery_steps"]  # type: ignore[no-any-return]

    @property
    def final_distance_m(self) -> float:
        """Distance from the final pose to the goal's centre."""
        return self._d["final_distance_m"]  # type: ignore[no-any-return]

    def metrics(self) -> dict[str, Any]:
        """The metrics as a dict (no arrays)."""
        return {k: self._d[k] for k in _METRICS}

    def __repr__(self) -> str:
        return f"TrialResult(outcome={self.outcome!r}, steps={self.steps}, collisions={self.collisions})"


def _goals(goals: Iterable[Goal] | None) -> list[Any] | None:
    return None if goals is None else list(goals)


def run_trial(
    arena: Arena,
    controller: Controller,
    start: _Pose,
    *,
    goal: Goal | None = None,
    other_goals: Iterable[Goal] | None = None,
    seed: int | None = None,
    max_steps: int | None = None,
) -> TrialResult:
    """Runs one trial from `start` (x, y, heading). `goal`: "home" (default), a route name,
    or (x, y, radius); `other_goals`: regions that end the trial as a wrong goal when
    the robot comes into one; `seed`: sensor and actuator noise (None: noise-free).
    """
    ctl, others = _controller(controller), _goals(other_goals)
    return TrialResult(_psdm.run_trial(arena._native, ctl, start, goal, others, seed, max_steps))


def run_trials(
    arena: Arena,
    controller: Controller,
    starts: _Floats,
    *,
    goal: Goal | None = None,
    other_goals: Iterable[Goal] | None = None,
    seeds: int | Sequence[int] | None = None,
    max_steps: int | None = None,
    kidnaps: _Floats | None = None,
) -> list[TrialResult]:
    """Runs a batch of trials from `starts` (N, 3): natively and in parallel for a Teacher,
    a Navigator or a memory; one by one for a Python callable. `seeds`: None
    (noise-free), an int s (trial i gets s + i) or N ints. `kidnaps` (N, 4): trial
    i is carried to (x, y, heading) = row[1..4] before step row[0] (a step < 1: never).
    """
    ctl, others = _controller(controller), _goals(other_goals)
    records = _psdm.run_trials(arena._native, ctl, starts, goal, others, seeds, max_steps, kidnaps)
    return [TrialResult(r) for r in records]


Behaviour: TypeAlias = Literal["navigation", "avoidance", "recovery"]


class Episode:
    """A trial driven one step at a time: `sense()` reads the sensors at the current
    pose (drawing their noise), `act((speed, steering), reflexes=True)` takes a step.
    Driven by a controller's commands it is the trial `run_trial` runs with the same
    seed, step for step. The arguments are `run_trial`'s.
    """

    __slots__ = ("_native",)

    def __init__(
        self,
        arena: Arena,
        start: _Pose,
        *,
        goal: Goal | None = None,
        other_goals: Iterable[Goal] | None = None,
        seed: int | None = None,
        max_steps: int | None = None,
    ) -> None:
        self._native = _psdm.Episode(arena._native, start, goal, _goals(other_goals), seed, max_steps)

    def sense(self) -> Readings:
        """Reads the sensors at the current pose; the readings the next `act` decides on."""
        return Readings(self._native.sense())

    def act(
        self, action: Sequence[float] | _Floats, *, reflexes: bool = True
    ) -> tuple[Behaviour, tuple[float, float], bool]:
        """One step with the navigation command (speed m/s, steering rad), clamped to the
        robot's limits; with `reflexes` the collision recovery and obstacle avoidance
        layers may inhibit it. Returns (behaviour, executed command, collision began).
        """
        behaviour, command, collision = self._native.act(action, reflexes)
        return behaviour, command, collision  # type: ignore[return-value]

    @property
    def pose(self) -> tuple[float, float, float]:
        """The pose now (x, y, heading)."""
        return self._native.state()["pose"]  # type: ignore[no-any-return]

    @property
    def steps(self) -> int:
        """Steps taken."""
        return self._native.state()["steps"]  # type: ignore[no-any-return]

    @property
    def done(self) -> bool:
        """Whether the trial has ended (an outcome, or max_steps taken)."""
        return self._native.state()["done"]  # type: ignore[no-any-return]

    @property
    def outcome(self) -> Literal["success", "wrong_goal", "collisions", "stuck"] | None:
        """ "success", "wrong_goal", "collisions" or "stuck" once the trial ended so, else None
        (also at max_steps: that ends a trial as a timeout only in `result()`)."""
        return self._native.state()["outcome"]  # type: ignore[no-any-return]

    @property
    def reached(self) -> str | None:
        """The goal the robot is in, once it reached one: the trial's goal or another's name."""
        return self._native.state()["reached"]  # type: ignore[no-any-return]

    def result(self) -> TrialResult:
        """The trial so far as a TrialResult (a timeout if it has not ended otherwise)."""
        return TrialResult(self._native.result())
