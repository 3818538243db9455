"""Reading psdm's documents: run.json (`psdm navigate`) and results.json (`psdm
eval`), checked as they are read, each error naming the document and the part of
it that is wrong. `psdm show`, the replay and the Rerun door read through these."""

from __future__ import annotations

from typing import Any

import numpy as np

import psdm


def generates_arenas(record: dict[str, Any]) -> bool:
    """Whether a suite record is of a suite that generates its own arenas (the
    sweep): it lists them under "arenas" instead of one "arena"."""
    return "arenas" in record and "arena" not in record


def trajectory(t: Any, where: str) -> dict[str, Any]:
    """A trajectory of a run or results document, checked: poses (T + 1, 3) of
    finite numbers (the start, then one per step) and behaviours (T,) of the three
    layers' codes."""
    if not isinstance(t, dict):
        raise psdm.ParameterError(f"{where}: expected an object with poses and behaviours")
    for k in ("poses", "behaviours"):
        if k not in t:
            raise psdm.ParameterError(f"{where}.{k} is missing")
    try:
        poses = np.asarray(t["poses"], dtype=float)
        beh = np.asarray(t["behaviours"], dtype=float)
    except (TypeError, ValueError):
        raise psdm.ParameterError(f"{where}: poses and behaviours must be arrays of numbers") from None
    if poses.ndim != 2 or poses.shape[1] != 3 or not np.isfinite(poses).all():
        raise psdm.ParameterError(f"{where}.poses: expected rows of 3 finite numbers (x, y, heading)")
    if beh.ndim != 1 or len(beh) not in (len(poses) - 1, len(poses)) or not np.isin(beh, (0, 1, 2)).all():
        raise psdm.ParameterError(f"{where}.behaviours: expected one of 0, 1, 2 per step")
    return t | {"poses": poses, "behaviours": beh.astype(int)}


def arena_of(part: Any, where: str) -> psdm.Arena:
    try:
        return psdm.Arena.from_toml(part["arena"]["toml"], str(part["arena"]["source"]))
    except (KeyError, TypeError):
        raise psdm.ParameterError(f"{where}.arena: expected the arena's toml and source") from None


def chosen_suite(doc: dict[str, Any], suite: str | None) -> tuple[dict[str, Any], str]:
    """The suite record a results document's figure or replay shows (the first by
    default), and how errors name it."""
    suites = doc.get("suites")
    if not isinstance(suites, list) or not all(isinstance(s, dict) and "suite" in s for s in suites):
        raise psdm.ParameterError("not a psdm run.json or results.json (no 'kind' = 'run' and no list of 'suites')")
    if not suites:
        raise psdm.ParameterError("results.json holds no suites")
    chosen = next((s for s in suites if suite is None or s["suite"] == suite), None)
    if chosen is None:
        raise psdm.ParameterError(f"--suite {suite!r}: not in this document ({[s['suite'] for s in suites]})")
    return chosen, f"results.json: suite {chosen['suite']!r}"


def chosen_method(chosen: dict[str, Any], where: str, method: str | None) -> str:
    """`method`, checked against the suite's results; by default the method with the
    best mean success."""
    rates: dict[str, list[float]] = {}
    try:
        for r in chosen["results"]:
            rates.setdefault(str(r["method"]), []).append(float(r["success_rate"]))
    except (KeyError, TypeError, ValueError):
        raise psdm.ParameterError(f"{where}: results must be rows with a method and a success_rate") from None
    if not rates:
        raise psdm.ParameterError(f"{where}: no results")
    if method is None:
        return max(rates, key=lambda m: float(np.mean(rates[m])))
    if method not in rates:
        raise psdm.ParameterError(f"--method {method!r}: expected one of {sorted(rates)}")
    return method


def kept(chosen: dict[str, Any], where: str, method: str) -> list[tuple[int, Any]]:
    """The suite's kept trajectories of `method`, with their index in the record."""
    kept = chosen.get("trajectories", [])
    if not isinstance(kept, list):
        raise psdm.ParameterError(f"{where}: trajectories must be a list")
    return [(i, t) for i, t in enumerate(kept) if isinstance(t, dict) and t.get("method") == method]
