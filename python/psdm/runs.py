"""What the command line does, as Python functions: train a navigator, run one
navigation trial, and re-render saved documents."""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import drawsvg as dw
import numpy as np

import psdm
from psdm import documents
from psdm.experiments.charts import success_chart
from psdm.experiments.methods import locations_for, new_memory
from psdm.experiments.protocol import PROTOCOL
from psdm.experiments.report import sweep_plot
from psdm.experiments.training import arena_info, arena_text, record_demos, training_error
from psdm.extras import door
from psdm.render import render_arena
from psdm.replay import Trial, trial_trajectory, write_replay, write_replay_page

MEMORIES = ("self-organizing", "predictive", "nearest-neighbour")
PathLike = str | os.PathLike[str]


def parse_gamma(text: str) -> str | list[float]:
    """'uniform', 'learned' or comma-separated weights."""
    if text in ("uniform", "learned"):
        return text
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise psdm.ParameterError(f"gamma {text!r}: expected uniform, learned or comma-separated weights") from None


def cli_memory(
    memory: str,
    *,
    locations: int,
    history: int,
    gamma: str,
    seed: int,
    context_lag: int = 0,
    perception_dim: int = psdm.PERCEPTION_DIM,
    **params: Any,
) -> psdm.SelfOrganizingSDM | psdm.PredictiveSDM | psdm.NearestNeighbour:
    """The memory a navigator with this `context_lag` drives, of perceptions of
    `perception_dim` values (its input_dim is `psdm.address_dim(context_lag,
    perception_dim)`)."""
    if context_lag < 0:
        raise psdm.ParameterError(f"context_lag = {context_lag}: expected an integer >= 0")
    if memory in MEMORIES:
        g = parse_gamma(gamma) if memory == "predictive" else "uniform"
        return new_memory(
            memory,
            locations=locations,
            seed=seed,
            history=history,
            gamma=g,
            context_lag=context_lag,
            perception_dim=perception_dim,
            **params,
        )
    if memory == "kanerva":
        raise psdm.ParameterError(
            "memory 'kanerva': Kanerva's SDM stores binary words at binary addresses; the robot's perception "
            "and motors are continuous, so it cannot drive the robot (use psdm.KanervaSDM from Python)"
        )
    raise psdm.ParameterError(f"memory {memory!r}: expected one of {', '.join(MEMORIES)}")


#: Options of `train_navigator` that only the predictive memory uses.
PREDICTIVE_ONLY = ("history", "gamma")


def check_options(memory: str, options: dict[str, Any]) -> None:
    """One clear error for an option the memory does not use, instead of ignoring
    it: the lookup table uses none of the SDM options, the self-organizing memory
    has no history and no gamma. `options` holds what the caller gave (None: not
    given)."""
    for name, value in options.items():
        if value is None:
            continue
        if memory == "nearest-neighbour" or (memory == "self-organizing" and name in PREDICTIVE_ONLY):
            flag = "--" + name.replace("_", "-")
            raise psdm.ParameterError(f"{flag} = {value}: not used by the {memory} memory")


def demonstrations(
    *,
    arena: PathLike | None,
    logs: Sequence[PathLike],
    routes: Sequence[str] | None,
    per_route: int,
    seed: int,
    bags: Sequence[PathLike] = (),
    bag_options: dict[str, Any] | None = None,
    notes: list[str] | None = None,
) -> list[psdm.Demonstration]:
    """Records an arena's routes with the teacher (noise on; a recording that does not
    reach its goal is driven again with the next seed, as in the suites), or reads logs,
    or ROS bags (`bag_options`: `psdm.bags.read_bag`'s keywords; what a bag's report
    says is appended to `notes`)."""
    if bags:
        read_bag = door("ros").read_bag

        out: list[psdm.Demonstration] = []
        for b in bags:
            read = read_bag(b, **(bag_options or {}))
            out += read.demonstrations
            if notes is not None:
                notes += read.report.lines()
        return out
    if arena is not None:
        a = psdm.Arena.load(arena)
        names = list(routes) if routes else a.route_names
        if not names:
            raise psdm.ParameterError(f"{arena}: the arena has no routes to record")
        for n in names:
            psdm.Teacher(a, n)  # an unknown route name fails here, before any work
        demos, _ = record_demos(a, seed, replace(PROTOCOL, demos_per_route=per_route), names)
        return demos
    return [psdm.load_log(p) for p in logs]


def train_navigator(
    output: PathLike,
    *,
    arena: PathLike | None = None,
    logs: Sequence[PathLike] = (),
    bags: Sequence[PathLike] = (),
    bag_options: dict[str, Any] | None = None,
    routes: Sequence[str] | None = None,
    memory: str = "predictive",
    locations: int | None = None,
    history: int | None = None,
    epochs: int = PROTOCOL.epochs,
    gamma: str | None = None,
    demos_per_route: int = PROTOCOL.demos_per_route,
    seed: int = 0,
    context_lag: int = 0,
    destination: str | None = None,
    progress: Callable[[str], None] | None = None,
    **params: Any,
) -> dict[str, Any]:
    """Trains a navigator and writes it (atomically) to `output`; returns a summary.
    `progress`, if given, is called with the name of each phase as it starts.
    `context_lag` > 0 addresses the memory with the perception and the one that
    many steps back (docs/memories.md, "Context address"). The SDM options
    (`locations`, `history`, `gamma` and `params` such as `beta`) default to the
    protocol's and the memories' defaults when None (`locations`: one location per
    training pair); giving one that `memory` does not use is a
    `psdm.ParameterError`. `destination` ("belief", "goal", "graph" or "recognise") adds the destination
    code to the address (docs/memories.md, "The destination navigator"). `bags`
    (ROS bags, read with `bag_options`) replace the arena or the logs; the summary's
    "notes" say what the bags' reports found (gaps, late stamps, dropped steps)."""
    check_options(memory, {"locations": locations, "history": history, "gamma": gamma, **params})
    if destination not in (None, "belief", "goal", "graph", "recognise"):
        raise psdm.ParameterError(f"--destination {destination!r}: expected belief, goal, graph or recognise")

    def memory_with(
        count: int, dim: int = psdm.PERCEPTION_DIM
    ) -> psdm.SelfOrganizingSDM | psdm.PredictiveSDM | psdm.NearestNeighbour:
        return cli_memory(
            memory,
            locations=count,
            history=psdm.DEFAULTS["history"] if history is None else history,
            gamma="uniform" if gamma is None else gamma,
            seed=seed,
            context_lag=context_lag,
            perception_dim=dim,
            **{k: v for k, v in params.items() if v is not None},
        )

    def phase(text: str) -> None:
        if progress is not None:
            progress(text)

    memory_with(1 if locations is None else locations)  # every parameter is checked before any recording
    if bags:
        phase(f"reading {len(bags)} bag(s)")
    else:
        phase(f"reading {len(logs)} log(s)" if logs else f"recording {demos_per_route} demonstration(s) per route")
    notes: list[str] = []
    demos = demonstrations(
        arena=arena,
        logs=logs,
        routes=routes,
        per_route=demos_per_route,
        seed=seed,
        bags=bags,
        bag_options=bag_options,
        notes=notes,
    )
    mem = memory_with(locations_for(demos, locations), demos[0].perception.shape[1])
    steps = sum(len(d) for d in demos)
    phase(f"training the {memory} memory on {len(demos)} demonstrations, {steps * epochs} steps")
    nav = psdm.Navigator.fit(mem, demos, epochs=epochs, context_lag=context_lag, destination=destination)
    phase("measuring the training error")
    err = training_error(nav, demos)
    trained = nav.memory
    temperature = getattr(trained, "temperature", None)
    meta: dict[str, Any] = {
        "memory": memory,
        "psdm_version": psdm.__version__,
        "trained_on": {
            "arena": str(arena) if arena is not None else None,
            "logs": [str(p) for p in logs],
            "bags": [str(p) for p in bags],
            "routes": sorted({d.route for d in demos if d.route}),
            "demonstrations": len(demos),
            "steps": steps,
            "epochs": epochs,
            "seed": seed,
        },
        "training_error": err,
    }
    nav.save(output, metadata=meta)
    return {
        "output": str(output),
        "memory": memory,
        "context_lag": context_lag,
        "destination": destination,
        "destinations": [name for name, _ in nav.destinations],
        "demonstrations": len(demos),
        "steps": steps,
        "temperature": temperature,
        "training_error": err,
        "notes": notes,
    }


def _nearest_route(a: psdm.Arena, start: Sequence[float]) -> tuple[str, str]:
    """The goal of a run given none on an arena without a [home]: the route whose
    start is nearest the robot's, and the line that says so."""
    if not a.route_names:
        raise psdm.ParameterError(f"--goal: arena '{a.name}' has no [home] and no routes; nothing to go to")
    dist = {r: math.hypot(a.start_pose(r)[0] - start[0], a.start_pose(r)[1] - start[1]) for r in a.route_names}
    route = min(a.route_names, key=lambda r: dist[r])
    goals = ", ".join(a.route_names)
    return (
        route,
        f"no --goal and no [home]: going to route '{route}', whose start is nearest"
        f" ({dist[route]:.2f} m; goals: {goals})",
    )


def navigate_run(
    model: PathLike,
    arena: PathLike,
    start: Sequence[float],
    *,
    goal: str | None = None,
    max_steps: int | None = None,
    seed: int | None = 0,
) -> dict[str, Any]:
    """One trial of a saved navigator; the run document (docs/results-format.md)."""
    nav = psdm.Navigator.load(model)
    a = psdm.Arena.load(arena)
    goal_chosen = None
    if goal is None and a.home is None:
        goal, goal_chosen = _nearest_route(a, start)
    others = a.rival_goals(goal)
    res = psdm.run_trial(a, nav, start, goal=goal, other_goals=others, seed=seed, max_steps=max_steps)
    # What the navigator recalled at each step (the replay's summary) and its belief.
    drawn = trial_trajectory(a, res, nav)
    return {
        "schema_version": 1,
        "kind": "run",
        "psdm_version": psdm.__version__,
        "model": str(model),
        "arena": {"name": a.name} | arena_info(arena_text(arena), str(arena)),
        "body": {"drive": a.drive, "layout": [list(g) for g in a.perception_layout]},
        "start": list(start),
        "goal": res.goal,
        "goal_chosen": goal_chosen,
        "seed": seed,
        "metrics": res.metrics(),
        "trajectory": {
            "poses": np.round(res.poses, 4).tolist(),
            "behaviours": res.behaviours.tolist(),
            "motors": np.round(res.motors, 5).tolist(),
            "perceptions": np.round(res.perceptions, 6).tolist(),
        }
        | {k: drawn[k] for k in ("recall", "destinations", "beliefs", "estimates", "plans") if k in drawn},
    } | ({} if nav.graph_nodes is None else {"graph_nodes": np.round(nav.graph_nodes[:, :2], 3).tolist()})


def render_document(
    doc: dict[str, Any], *, suite: str | None = None, method: str | None = None, chart: bool = False
) -> dw.Drawing:
    """The figure of a run document or of one suite of a results document (with
    `chart`, the suite's success chart); a document that is not one is a
    ParameterError naming what is wrong."""
    if doc.get("kind") == "run":
        if chart:
            raise psdm.ParameterError("--chart: a run.json has no success chart; give a results.json")
        a = documents.arena_of(doc, "run.json")
        t = documents.trajectory(doc.get("trajectory"), "run.json: trajectory")
        try:
            metrics = doc["metrics"]
            title = f"{a.name}: {metrics['outcome']} ({Path(str(doc['model'])).name})"
            t |= {"outcome": metrics["outcome"], "reached": metrics.get("reached")}
        except (KeyError, TypeError):
            raise psdm.ParameterError("not a complete run.json: metrics.outcome or model is missing") from None
        return render_arena(a, trajectories=[t], title=title, graph=doc.get("graph_nodes"))
    chosen, where = documents.chosen_suite(doc, suite)
    if documents.generates_arenas(chosen):
        return sweep_plot(chosen)
    if chart:
        try:
            return success_chart(chosen)
        except (KeyError, TypeError, ValueError):
            raise psdm.ParameterError(f"{where}: results and methods must be complete rows to chart") from None
    method = documents.chosen_method(chosen, where, method)
    a = documents.arena_of(chosen, where)
    traj = [documents.trajectory(t, f"{where}: trajectories[{i}]") for i, t in documents.kept(chosen, where, method)]
    return render_arena(a, trajectories=traj, title=f"{chosen['suite']}: {method}")


def replay_document(
    doc: dict[str, Any],
    path: PathLike,
    *,
    suite: str | None = None,
    method: str | None = None,
    trajectory: int = 0,
) -> int:
    """Writes the animated replay (psdm.replay) of a run document, or of one kept
    trajectory of a results document; returns its size in bytes."""
    if doc.get("kind") == "run":
        a = documents.arena_of(doc, "run.json")
        t = documents.trajectory(doc.get("trajectory"), "run.json: trajectory")
        m = doc.get("metrics", {})
        outcome = str(m.get("outcome")) + (f" at {m['reached']}" if m.get("reached") else "")
        title = f"{a.name}: run to {doc.get('goal')} (seed {doc.get('seed')}), {outcome}"
        return write_replay(a, t, path, title=title, outcome=outcome)
    chosen, where = documents.chosen_suite(doc, suite)
    method = documents.chosen_method(chosen, where, method)
    a = documents.arena_of(chosen, where)
    mine = [i for i, _ in documents.kept(chosen, where, method)]
    if not mine:
        raise psdm.ParameterError(f"{where}: no trajectories of {method} kept")
    if not 0 <= trajectory < len(mine):
        raise psdm.ParameterError(
            f"--trajectory {trajectory}: {method} has {len(mine)} kept trajectories (0-{len(mine) - 1})"
        )
    # Every kept trajectory of the suite, each method's numbered from 0 as
    # --trajectory counts them; the page opens on the one asked for.
    trials: list[Trial] = []
    counts: dict[str, int] = {}
    initial = 0
    for raw in chosen.get("trajectories", []):
        if not isinstance(raw, dict) or not isinstance(raw.get("method"), str):
            continue
        m = raw["method"]
        n = counts.get(m, 0)
        counts[m] = n + 1
        t = documents.trajectory(raw, f"{where}: {m} trajectory {n}")
        ended = str(t.get("outcome")) if t.get("outcome") else None
        # The trial's goal: its route's (aliasing, branching, one-one), else home.
        goal = t.get("route") or "home"
        reached = f" at {t['reached']}" if t.get("reached") and t.get("reached") != goal else ""
        start_set = f" ({t['start_set']})" if t.get("start_set") else ""
        title = f"{chosen['suite']}: {m}, trajectory {n}, to {goal}: {ended}{reached}"
        label = f"{n}: to {goal}{start_set}, {ended}{reached}"
        if m == method and n == trajectory:
            initial = len(trials)
        trials.append(Trial(t, title, ended, m, label))
    heading = f"{chosen['suite']} ({a.name}): {len(trials)} kept trajectories of {len(counts)} methods"
    return write_replay_page(a, trials, path, title=heading, initial=initial)


def _route_distance(arena: psdm.Arena, xy: np.ndarray) -> np.ndarray:
    """Each point's distance to the nearest training route (its waypoint polyline)."""
    best = np.full(len(xy), np.inf)
    for name in arena.route_names:
        w = arena.waypoints(name)
        for a, b in zip(w[:-1], w[1:], strict=True):
            ab = b - a
            t = np.clip(((xy - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
            best = np.minimum(best, np.linalg.norm(xy - (a + t[:, None] * ab), axis=1))
    return best


def phase_lines(run: dict[str, Any], *, limit: int = 12) -> list[str]:
    """`navigate --verbose`: the time in each behaviour, the phases (runs of one
    behaviour) in order, and where the run first left the demonstrated region (more
    than the protocol's near-route distance from every training route)."""
    a = documents.arena_of(run, "run.json")
    t = documents.trajectory(run.get("trajectory"), "run.json: trajectory")
    beh, poses = t["behaviours"], t["poses"]
    dt = float(a.config["robot"]["dt_secs"])
    names = ("navigation", "avoidance", "recovery")
    total = ", ".join(f"{names[b]} {dt * int((beh == b).sum()):.1f} s" for b in range(3))
    lines = [f"  time in each behaviour: {total}"]
    phases: list[tuple[int, int, int]] = []
    for i, b in enumerate(beh):
        if phases and phases[-1][0] == b:
            phases[-1] = (b, phases[-1][1], i + 1)
        else:
            phases.append((int(b), i, i + 1))
    shown = ", ".join(f"{names[b]} {dt * lo:.1f}-{dt * hi:.1f} s" for b, lo, hi in phases[:limit])
    more = f" and {len(phases) - limit} more" if len(phases) > limit else ""
    lines.append(f"  phases ({len(phases)}): {shown}{more}")
    far = _route_distance(a, poses[:, :2]) > PROTOCOL.near_route_lateral_m
    if far.any():
        i = int(np.argmax(far))
        back = int(np.argmax(~far[i:])) + i if (~far[i:]).any() else None
        again = f", back at {dt * back:.1f} s" if back is not None else ", not back by the end"
        lines.append(
            f"  left the demonstrated region (> {PROTOCOL.near_route_lateral_m:g} m from every training route) at "
            f"{dt * i:.1f} s, at ({poses[i, 0]:.2f}, {poses[i, 1]:.2f}){again}"
        )
    else:
        lines.append(f"  stayed within {PROTOCOL.near_route_lateral_m:g} m of the training routes")
    return lines
