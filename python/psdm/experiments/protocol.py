"""The evaluation protocol: every number the suites use, in one place. The same
values serve every arena; nothing here knows which arena a suite runs on."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from psdm import starts


@dataclass(frozen=True)
class Protocol:
    # Training data: each route driven by the teacher this many times, with sensor and
    # actuator noise and the operator's wander (arena [behaviours] teacher_wander_*).
    demos_per_route: int = 12
    epochs: int = 1
    # beta of equation 4 for every SDM method, replacing each method's own (None:
    # the method's, which is psdm's default or Method.beta); scripts/seed_banks.py.
    beta: float | None = None
    # Locations of every SDM; None: one location per training pair (docs/experiments.md
    # says why: docs/history/results-2026-12-16.md, "Data and capacity").
    locations: int | None = None
    histories: tuple[int, ...] = (2, 4, 8, 16)
    # The context address (an extension beyond the seed): the perception of this many
    # seconds back joins the current one in the memory's address, for the methods
    # named "...-ctx"; the lag in steps is round(context_secs / the arena's dt).
    context_secs: float = 6.0
    # Homing start sets (the seed's figure 4).
    homing_trials: int = 50
    near_route_lateral_m: float = starts.NEAR_ROUTE_LATERAL_M
    near_route_heading_deg: float = starts.NEAR_ROUTE_HEADING_DEG
    min_home_distance_m: float = starts.MIN_GOAL_DISTANCE_M
    # Aliasing (the seed's figure 5): from each route's start, jittered.
    aliasing_trials_per_route: int = 25
    start_jitter_m: float = starts.START_JITTER_M
    start_jitter_deg: float = starts.START_JITTER_DEG
    # Told the goal (aliasing and branching): per route, trials from anywhere (at
    # least min_home_distance_m from the goal) and kidnapped (from the route's start,
    # carried to an anywhere pose after a fraction of the route's duration).
    told_trials_per_route: int = 25
    kidnap_after: tuple[float, float] = starts.KIDNAP_AFTER
    # One-one (the seed's figure 3(a)): one route followed from perturbed starts.
    one_one_trials: int = 50
    one_one_lateral_m: float = starts.PERTURBED_LATERAL_M
    one_one_heading_deg: float = starts.PERTURBED_HEADING_DEG
    # The sweep over fork arenas: shared stretch lengths and trials per route.
    sweep_lengths_m: tuple[float, ...] = (0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 6.0)
    sweep_trials_per_route: int = 10
    # Trajectories kept per method and start set for figures and `psdm show`.
    trajectories_kept: int = 4
    # The methods to run, by name (empty: every method; `psdm eval --methods`).
    methods: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


PROTOCOL = Protocol()
