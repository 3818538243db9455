"""Statistics of trial batches: Wilson intervals, SPL over the shortest paths of
`psdm.geodesic`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any


def wilson(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The 95% Wilson score interval of a binomial proportion."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


def summarise(results: Sequence[Any], shortest: Sequence[float], dt: float) -> dict[str, Any]:
    """The metrics of one batch (docs/results-format.md), from TrialResults or
    anything with their success, outcome, steps, path_length_m, collisions and
    avoidance_steps (the suites' Trial records)."""
    n = len(results)
    succ = [r for r in results if r.success]
    k = len(succ)
    lo, hi = wilson(k, n)
    outcomes: dict[str, int] = {}
    for r in results:
        outcomes[r.outcome] = outcomes.get(r.outcome, 0) + 1
    steps = sum(r.steps for r in results)
    spl_terms = []
    for r, ell in zip(results, shortest, strict=True):
        if not math.isfinite(ell):
            continue
        spl_terms.append(ell / max(r.path_length_m, ell, 1e-9) if r.success else 0.0)
    return {
        "n": n,
        "successes": k,
        "success_rate": k / n if n else 0.0,
        "success_ci95": [lo, hi],
        "wrong_goal_rate": outcomes.get("wrong_goal", 0) / n if n else 0.0,
        "mean_time_to_goal_secs": (sum(r.steps for r in succ) * dt / k) if k else None,
        "collisions_per_trial": sum(r.collisions for r in results) / n if n else 0.0,
        "avoidance_share": sum(r.avoidance_steps for r in results) / steps if steps else 0.0,
        "spl": sum(spl_terms) / len(spl_terms) if spl_terms else 0.0,
        # Trials whose start has no free grid path to the goal are left out of SPL.
        "spl_trials": len(spl_terms),
        "outcomes": outcomes,
    }
