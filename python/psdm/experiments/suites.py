"""The suites: homing, aliasing, the aliasing sweep, branching and one-one (the
seed's four cases of its figure 3(a)). Each returns a plain dict
(the schema in docs/results-format.md) and never looks at which arena it runs."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

import psdm
from psdm import starts
from psdm.examples import ARENAS
from psdm.experiments.cache import ACTIVE, arena_hash, demos_hash
from psdm.experiments.executor import ACTIVE as EXECUTOR
from psdm.experiments.forks import fork_toml
from psdm.experiments.methods import Method, build_navigator, methods_for
from psdm.experiments.protocol import PROTOCOL, Protocol
from psdm.experiments.seeds import derive_seed
from psdm.experiments.stats import summarise
from psdm.experiments.training import arena_info, arena_text, record_demos, training_error
from psdm.geodesic import Geodesic, check_grid
from psdm.parallel import map_threads, threads
from psdm.replay import localised

EXAMPLES = ARENAS
Progress = Callable[[str, int], None]


class StartSet(NamedTuple):
    """Trials from `poses` (N, 3) to `goal`, `others` ending them as wrong goals;
    `route` names the route the starts belong to (None: the arena). `kidnaps`
    (N, 4): when and where each trial's robot is carried (None: never).
    `told_only`: run only for the methods told the goal (from anywhere, a method
    that is not told has no goal to go to)."""

    name: str
    route: str | None
    poses: np.ndarray
    goal: str
    others: list[str]
    kidnaps: np.ndarray | None = None
    told_only: bool = False


def builtin_arena(suite: str) -> Path:
    """The example arena a suite runs on by default (the one-one suite follows the
    first route of the homing arena); the sweep generates its own."""
    example = get_suite(suite).example
    if example is None:
        raise psdm.ParameterError(f"suite '{suite}' generates its own arenas; it takes none")
    return EXAMPLES / f"{example}.toml"


@dataclass(frozen=True)
class Trial:
    """What the suites read of a trial (a TrialResult's metrics and path), as plain
    values that cross processes."""

    success: bool
    outcome: str
    reached: str | None
    steps: int
    path_length_m: float
    collisions: int
    avoidance_steps: int
    poses: np.ndarray
    behaviours: np.ndarray
    beliefs: np.ndarray | None
    #: A graph navigator's estimate and plan per step (None for the others).
    estimates: np.ndarray | None = None
    plans: list[np.ndarray] | None = None

    @staticmethod
    def of(r: psdm.TrialResult) -> Trial:
        return Trial(
            r.success,
            r.outcome,
            r.reached,
            r.steps,
            r.path_length_m,
            r.collisions,
            r.avoidance_steps,
            np.array(r.poses),
            np.array(r.behaviours),
            None if r.beliefs is None else np.array(r.beliefs),
            None if r.estimates is None else np.array(r.estimates),
            None if r.plans is None else [np.array(p) for p in r.plans],
        )


#: An arena's TOML text and where it came from: what a task rebuilds the arena from.
Source = tuple[str, str]


def batch_seed(seed: int, index: int) -> int:
    """The noise seed of a suite's trial batch `index` (its start set's place in
    the suite's list) on `seed`; trial i of the batch gets it + i."""
    return derive_seed(seed, "trials", index)


def run_start_set(arena: psdm.Arena, nav: psdm.Navigator, s: StartSet, seeds: int) -> list[Trial]:
    """One batch: a method's navigator from every start of a start set."""
    res = psdm.run_trials(arena, nav, s.poses, goal=s.goal, other_goals=s.others, seeds=seeds, kidnaps=s.kidnaps)
    return [Trial.of(r) for r in res]


def trial_task(source: Source, nav: psdm.Navigator, s: StartSet, seeds: int) -> list[Trial]:
    """A batch of trials as a task of its own (the Ray executor's unit)."""
    return run_start_set(psdm.Arena.from_toml(*source), nav, s, seeds)


def record_task(
    source: Source, seed: int, p: Protocol, routes: Sequence[str] | None
) -> tuple[list[psdm.Demonstration], int]:
    """The recordings of an (arena, seed) as a task of its own (the Ray executor's unit)."""
    return record_demos(psdm.Arena.from_toml(*source), seed, p, routes)


def train_one(
    arena: psdm.Arena, demos: list[psdm.Demonstration], m: Method, seed: int, p: Protocol
) -> tuple[psdm.Navigator, dict[str, Any]]:
    """One method trained on the demonstrations as every suite trains it (the
    memory seeded from the suite's seed), and its training info."""
    t0 = time.perf_counter()
    nav = build_navigator(
        m, demos, seed=derive_seed(seed, "memory"), dt_secs=arena.config["robot"]["dt_secs"], protocol=p
    )
    return nav, m.describe() | {"train_secs": time.perf_counter() - t0, "training_error": training_error(nav, demos)}


def train_task(
    source: Source, demos: list[psdm.Demonstration], m: Method, seed: int, p: Protocol
) -> tuple[psdm.Navigator, dict[str, Any]]:
    """Training one method as a task of its own (the Ray executor's unit)."""
    with threads(1):
        return train_one(psdm.Arena.from_toml(*source), demos, m, seed, p)


def _keep(result: Trial, method: str, start_set: str, route: str | None, nav: psdm.Navigator) -> dict[str, Any]:
    out = {
        "method": method,
        "start_set": start_set,
        "route": route,
        "outcome": result.outcome,
        "reached": result.reached,
        "poses": np.round(result.poses, 3).tolist(),
        "behaviours": result.behaviours.tolist(),
    }
    if result.beliefs is not None:
        # The belief over the navigator's destinations after every step.
        out["destinations"] = [name for name, _ in nav.destinations]
        out["beliefs"] = np.round(result.beliefs, 4).tolist()
    return out | localised(result)


def _train_all(
    arena: psdm.Arena,
    source: Source,
    demos: list[psdm.Demonstration],
    methods: list[Method],
    seed: int,
    p: Protocol,
    progress: Progress | None = None,
) -> list[tuple[Method, psdm.Navigator, dict[str, Any]]]:
    """Trains every method, several at once (a memory's training step is serial
    below about 8,000 locations of 16 values, so the cores share the methods; with
    the Ray executor, one task per method); each result is the one training alone
    would give. `train_secs` is each method's own wall time, while the others
    train beside it. With a cache (psdm.experiments.cache), a method trained
    before on the same data is loaded instead."""
    cache, ex = ACTIVE.get(), EXECUTOR.get()  # read here: worker threads do not inherit them
    keys: list[str] = []
    if cache is not None:
        arena_key, demos_key = arena_hash(arena), demos_hash(demos)
        training = {
            "epochs": p.epochs,
            "locations": p.locations,
            "beta": p.beta,
            "dt": arena.config["robot"]["dt_secs"],
        }
        keys = [
            cache.key(arena=arena_key, seed=seed, demos=demos_key, method=m.describe(), training=training)
            for m in methods
        ]
    if progress:
        progress(f"training {len(methods)} methods", 0)

    Trained = tuple[psdm.Navigator, dict[str, Any]]

    def lookup(i: int) -> Trained | None:
        return cache.load(keys[i]) if cache is not None else None

    def keep(i: int, trained: Trained) -> Trained:
        if cache is not None:
            cache.store(keys[i], *trained)
        return trained

    finished = iter(range(1, len(methods) + 1))  # next() is atomic under the GIL

    def one(i: int) -> Trained:
        trained = lookup(i) or keep(i, train_one(arena, demos, methods[i], seed, p))
        if progress:
            progress(f"trained {next(finished)} of {len(methods)} methods ({methods[i].name})", 0)
        return trained

    if ex is None:
        out = map_threads(one, list(range(len(methods))))
    else:
        found = [lookup(i) for i in range(len(methods))]
        todo = [i for i, h in enumerate(found) if h is None]
        demos_ref = ex.put(demos)

        def trained_one(j: int) -> None:
            if progress:
                progress(f"{ex.tasks_done} tasks done, trained {methods[todo[j]].name}", 0)

        done = ex.run(train_task, [(source, demos_ref, methods[i], seed, p) for i in todo], on_done=trained_one)
        for i, trained in zip(todo, done, strict=True):
            found[i] = keep(i, trained)
        out = [h for h in found if h is not None]
    return [(m, nav, info) for m, (nav, info) in zip(methods, out, strict=True)]


def _batches(
    arena: psdm.Arena,
    source: Source,
    trained: list[tuple[Method, psdm.Navigator, dict[str, Any]]],
    sets: Sequence[StartSet],
    seed: int,
    p: Protocol,
    progress: Progress | None,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]], list[dict[str, Any]]]:
    """Runs every method on every start set; the same starts and noise seeds for all
    (with the Ray executor, one task per method and start set). Returns the summary
    rows, the kept trajectories, and per-route reached counts."""
    dt = arena.config["robot"]["dt_secs"]
    geo: dict[str, Geodesic] = {}
    rows: list[dict[str, Any]] = []
    kept: list[dict[str, Any]] = []
    per_route: list[dict[str, Any]] = []
    seeds = [batch_seed(seed, idx) for idx in range(len(sets))]
    ex = EXECUTOR.get()
    ran: dict[tuple[int, int], list[Trial]] = {}

    def runs(mi: int, idx: int) -> bool:
        return trained[mi][0].told_goal or not sets[idx].told_only

    if ex is not None:
        calls = [(mi, idx) for mi in range(len(trained)) for idx in range(len(sets)) if runs(mi, idx)]
        refs = [ex.put(nav) for _, nav, _ in trained]

        def finished(j: int) -> None:
            mi, idx = calls[j]
            if progress:  # the bar advances by the trials of each finished task, and counts the tasks
                progress(f"{ex.tasks_done} tasks done, trials of {trained[mi][0].name}", len(sets[idx].poses))

        args = [(source, refs[mi], sets[idx], seeds[idx]) for mi, idx in calls]
        ran = dict(zip(calls, ex.run(trial_task, args, on_done=finished), strict=True))
    for mi, (method, nav, _) in enumerate(trained):
        by_set: dict[str, list[tuple[Trial, float]]] = {}
        for idx, st in enumerate(sets):
            if not runs(mi, idx):
                continue
            set_name, route, poses, goal = st.name, st.route, st.poses, st.goal
            gx, gy, gr = arena.goal_region(goal)
            if goal not in geo:
                geo[goal] = Geodesic(arena, (gx, gy))
            res = ran[(mi, idx)] if ex is not None else run_start_set(arena, nav, st, seeds[idx])
            # A kidnapped robot's shortest path starts where it is put.
            at = poses if st.kidnaps is None else st.kidnaps[:, 1:]
            shortest = [geo[goal].length(s[:2], gr) for s in at]
            by_set.setdefault(set_name, []).extend(zip(res, shortest, strict=True))
            per = p.trajectories_kept if route is None else 1
            chosen = list(res[:per])
            # The first failure too, so that the figures can show what went wrong.
            chosen += [r for r in res[per:] if not r.success][:1]
            kept.extend(_keep(r, method.name, set_name, route, nav) for r in chosen)
            if route is not None:
                reached: dict[str, int] = {}
                for r in res:
                    key = r.reached or r.outcome
                    reached[key] = reached.get(key, 0) + 1
                per_route.append(
                    {"method": method.name, "start_set": set_name, "route": route, "n": len(res), "reached": reached}
                )
            if progress and ex is None:
                progress(f"trials of {method.name}", len(poses))
        for set_name, pairs in by_set.items():
            row = summarise([r for r, _ in pairs], [s for _, s in pairs], dt)
            rows.append({"method": method.name, "start_set": set_name} | row)
    return rows, kept, per_route


def _suite_record(name: str, arena: psdm.Arena, info: dict[str, Any], seed: int, p: Protocol) -> dict[str, Any]:
    return {
        "suite": name,
        "arena": {"name": arena.name} | info,
        "seed": seed,
        "protocol": p.to_dict(),
    }


def _run_sets(
    arena: psdm.Arena,
    source: Source,
    sets: Sequence[StartSet],
    seed: int,
    p: Protocol,
    progress: Progress | None,
    routes: Sequence[str] | None = None,
) -> dict[str, Any]:
    """The part every suite shares: record (every route, or those named), train
    every method, run every start set."""
    t0 = time.perf_counter()
    if progress:
        progress("recording demonstrations", 0)
    ex = EXECUTOR.get()
    if ex is None:
        demos, discarded = record_demos(arena, seed, p, routes)
    else:  # the recordings of this (arena, seed) are a task too
        ((demos, discarded),) = ex.run(record_task, [(source, seed, p, routes)])
    trained = _train_all(arena, source, demos, methods_for(p), seed, p, progress)
    rows, kept, per_route = _batches(arena, source, trained, sets, seed, p, progress)
    out: dict[str, Any] = {
        "training": _training_info(demos) | {"discarded_recordings": discarded},
        "methods": [t[2] for t in trained],
        "results": rows,
    }
    if per_route:
        out["per_route"] = per_route
    return out | {"trajectories": kept, "elapsed_secs": time.perf_counter() - t0}


def _load(arena_path: Path) -> tuple[str, psdm.Arena]:
    """A suite's arena file: its text (recorded in the results) and the arena."""
    text = arena_text(arena_path)
    return text, psdm.Arena.from_toml(text, str(arena_path))


def _homing(
    arena_path: Path,
    *,
    seed: int,
    p: Protocol,
    progress: Progress | None = None,
) -> dict[str, Any]:
    text, arena = _load(arena_path)
    assert arena.home is not None  # run_suite checked the arena (check_suite)
    n = p.homing_trials
    home = arena.home[:2]
    rng = np.random.default_rng(derive_seed(seed, "starts"))
    sets: list[StartSet] = [
        StartSet(
            "near-route",
            None,
            starts.near_route(
                arena,
                n,
                rng,
                home,
                lateral_m=p.near_route_lateral_m,
                heading_deg=p.near_route_heading_deg,
                min_distance_m=p.min_home_distance_m,
            ),
            "home",
            [],
        ),
        StartSet(
            "anywhere", None, starts.anywhere(arena, n, rng, home, min_distance_m=p.min_home_distance_m), "home", []
        ),
    ]
    out = _suite_record("homing", arena, arena_info(text, str(arena_path)), seed, p)
    return out | {"trials_per_start_set": n} | _run_sets(arena, (text, str(arena_path)), sets, seed, p, progress)


def _training_info(demos: list[psdm.Demonstration]) -> dict[str, Any]:
    return {
        "demonstrations": len(demos),
        "steps": sum(len(d) for d in demos),
        "routes": sorted({d.route for d in demos if d.route}),
    }


def _aliasing(
    arena_path: Path,
    *,
    seed: int,
    p: Protocol,
    progress: Progress | None = None,
    name: str = "aliasing",
) -> dict[str, Any]:
    """Every route from its start (jittered), to its own goal. The branching suite
    (one-many) is the same on an arena whose routes share their start."""
    text, arena = _load(arena_path)
    source = (text, str(arena_path))
    out = _aliasing_on(arena, source, n=p.aliasing_trials_per_route, seed=seed, p=p, progress=progress, told=True)
    return _suite_record(name, arena, arena_info(text, str(arena_path)), seed, p) | out


def aliasing_start_sets(arena: psdm.Arena, *, n: int, seed: int, p: Protocol, told: bool = False) -> list[StartSet]:
    """The aliasing suite's start sets on `arena`: from every route's start, `n`
    trials to its own goal; with `told`, also `told_trials_per_route` from anywhere
    and kidnapped per route, for the methods told the goal (drawn after the route
    starts, so that those stay as they were). Set i runs with the noise seed
    batch_seed(seed, i)."""
    names = arena.route_names
    rng = np.random.default_rng(derive_seed(seed, "starts"))
    sets = [
        StartSet(
            "route-starts",
            r,
            starts.route_start(arena, r, n, rng, jitter_m=p.start_jitter_m, jitter_deg=p.start_jitter_deg),
            r,
            arena.rival_goals(r),
        )
        for r in names
    ]
    if told:
        m = p.told_trials_per_route
        for r in names:
            gx, gy, _ = arena.goal_region(r)
            poses = starts.anywhere(arena, m, rng, (gx, gy), min_distance_m=p.min_home_distance_m)
            sets.append(StartSet("anywhere", r, poses, r, arena.rival_goals(r), told_only=True))
        for r in names:
            steps = len(arena.record(r, noise=False))
            poses, kidnaps = starts.kidnapped(
                arena,
                r,
                m,
                rng,
                steps,
                after=p.kidnap_after,
                jitter_m=p.start_jitter_m,
                jitter_deg=p.start_jitter_deg,
                min_distance_m=p.min_home_distance_m,
            )
            sets.append(StartSet("kidnapped", r, poses, r, arena.rival_goals(r), kidnaps, told_only=True))
    return sets


def _aliasing_on(
    arena: psdm.Arena,
    source: Source,
    *,
    n: int,
    seed: int,
    p: Protocol,
    progress: Progress | None,
    told: bool = False,
) -> dict[str, Any]:
    """The start sets of aliasing_start_sets, run."""
    sets = aliasing_start_sets(arena, n=n, seed=seed, p=p, told=told)
    out = {"trials_per_route": n} | ({"told_trials_per_route": p.told_trials_per_route} if told else {})
    return out | _run_sets(arena, source, sets, seed, p, progress)


def _one_one(
    arena_path: Path,
    *,
    seed: int,
    p: Protocol,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """One-one: every method trained on the arena's first route alone, and started
    from perturbed poses around the route's start."""
    text, arena = _load(arena_path)
    route = arena.route_names[0]
    n = p.one_one_trials
    rng = np.random.default_rng(derive_seed(seed, "starts"))
    poses = starts.perturbed_start(
        arena, route, n, rng, lateral_m=p.one_one_lateral_m, heading_deg=p.one_one_heading_deg
    )
    sets: list[StartSet] = [StartSet("perturbed-starts", route, poses, route, [])]
    out = _suite_record("one-one", arena, arena_info(text, str(arena_path)), seed, p)
    run = _run_sets(arena, (text, str(arena_path)), sets, seed, p, progress, [route])
    return out | {"route": route, "trials_per_route": n} | run


def _sweep(*, seed: int, p: Protocol, progress: Progress | None = None) -> dict[str, Any]:
    """Success against the shared length L on the generated fork arenas."""
    t0 = time.perf_counter()
    rows, arenas = [], []
    for L in p.sweep_lengths_m:
        text = fork_toml(L)
        arena = psdm.Arena.from_toml(text, f"fork-{L:g}m")
        part = _aliasing_on(
            arena, (text, f"fork-{L:g}m"), n=p.sweep_trials_per_route, seed=seed, p=p, progress=progress
        )
        arenas.append({"shared_length_m": L, "name": arena.name} | arena_info(text, "generated"))
        for row in part["results"]:
            rows.append({"shared_length_m": L} | row)
    return {
        "suite": "sweep",
        "seed": seed,
        "protocol": p.to_dict(),
        "arenas": arenas,
        "results": rows,
        "elapsed_secs": time.perf_counter() - t0,
    }


def _needs_routes(least: int) -> Callable[[str, Path, psdm.Arena], None]:
    def check(name: str, path: Path, arena: psdm.Arena) -> None:
        if len(arena.route_names) < least:
            what = "a route to follow" if least == 1 else "at least two routes"
            raise psdm.ParameterError(f"{path}: the {name} suite needs {what}")

    return check


def _needs_home(name: str, path: Path, arena: psdm.Arena) -> None:
    if arena.home is None:
        raise psdm.ParameterError(f"{path}: the homing suite needs a [home]")
    if not arena.route_names:
        raise psdm.ParameterError(f"{path}: the homing suite needs routes to train on")


def _homing_size(arena: psdm.Arena | None, p: Protocol) -> int:
    return len(methods_for(p)) * 2 * p.homing_trials


def _aliasing_size(arena: psdm.Arena | None, p: Protocol) -> int:
    assert arena is not None
    told = sum(x.told_goal for x in methods_for(p)) * 2 * p.told_trials_per_route
    return len(arena.route_names) * (len(methods_for(p)) * p.aliasing_trials_per_route + told)


def _one_one_size(arena: psdm.Arena | None, p: Protocol) -> int:
    return len(methods_for(p)) * p.one_one_trials


def _sweep_size(arena: psdm.Arena | None, p: Protocol) -> int:
    return len(methods_for(p)) * 2 * p.sweep_trials_per_route * len(p.sweep_lengths_m)


@dataclass(frozen=True)
class Suite:
    """One suite: its name, the seed's figure 3(a) case it covers, the example arena
    it runs on by default (None: it generates its own arenas, one per shared
    length, and takes none), what it requires of an arena (`check` raises the
    error it would raise, before any work), how many trials it runs under a
    protocol (`size`, for progress), and `run`, which returns its record
    (docs/results-format.md)."""

    name: str
    case: str
    example: str | None
    check: Callable[[str, Path, psdm.Arena], None]
    size: Callable[[psdm.Arena | None, Protocol], int]
    run: Callable[..., dict[str, Any]]

    @property
    def takes_arena(self) -> bool:
        return self.example is not None


def _run_homing(path: Path | None, name: str, seed: int, p: Protocol, progress: Progress | None) -> dict[str, Any]:
    assert path is not None
    return _homing(path, seed=seed, p=p, progress=progress)


def _run_aliasing(path: Path | None, name: str, seed: int, p: Protocol, progress: Progress | None) -> dict[str, Any]:
    assert path is not None
    return _aliasing(path, seed=seed, p=p, progress=progress, name=name)


def _run_one_one(path: Path | None, name: str, seed: int, p: Protocol, progress: Progress | None) -> dict[str, Any]:
    assert path is not None
    return _one_one(path, seed=seed, p=p, progress=progress)


def _run_sweep(path: Path | None, name: str, seed: int, p: Protocol, progress: Progress | None) -> dict[str, Any]:
    return _sweep(seed=seed, p=p, progress=progress)


def _no_check(name: str, path: Path, arena: psdm.Arena) -> None:
    return None


#: Every suite, by name, in the order `all` runs them: the one registry that
#: dispatches on a suite's name.
SUITES: dict[str, Suite] = {
    s.name: s
    for s in (
        Suite("homing", "many-one", "homing", _needs_home, _homing_size, _run_homing),
        Suite("aliasing", "many-many", "aliasing", _needs_routes(2), _aliasing_size, _run_aliasing),
        Suite("sweep", "many-many", None, _no_check, _sweep_size, _run_sweep),
        Suite("branching", "one-many", "branching", _needs_routes(2), _aliasing_size, _run_aliasing),
        Suite("one-one", "one-one", "homing", _needs_routes(1), _one_one_size, _run_one_one),
    )
}


def get_suite(name: str) -> Suite:
    """The suite of that name; one ParameterError naming the choices otherwise."""
    if name not in SUITES:
        raise psdm.ParameterError(f"suite '{name}': expected one of {', '.join(SUITES)}")
    return SUITES[name]


def check_suite(name: str, arena_path: Path | None) -> None:
    """Raises the error a suite would raise on its arena, before any work is done."""
    suite = get_suite(name)
    if not suite.takes_arena:
        return
    path = arena_path or builtin_arena(name)
    arena = psdm.Arena.load(path)
    check_grid(arena)
    suite.check(name, path, arena)


def _with_trials(protocol: Protocol, trials: int | None) -> Protocol:
    """`trials` in place of every trial count of the protocol (None: as it is)."""
    if trials is None:
        return protocol
    if trials < 1:
        raise psdm.ParameterError(f"trials = {trials}: expected an integer >= 1")
    return replace(
        protocol,
        homing_trials=trials,
        aliasing_trials_per_route=trials,
        told_trials_per_route=trials,
        sweep_trials_per_route=trials,
        one_one_trials=trials,
    )


def suite_size(name: str, arena_path: Path | None, trials: int | None, p: Protocol = PROTOCOL) -> int:
    """How many trials a suite runs (for progress bars)."""
    suite = get_suite(name)
    arena = psdm.Arena.load(arena_path or builtin_arena(name)) if suite.takes_arena else None
    return suite.size(arena, _with_trials(p, trials))


def run_suite(
    name: str,
    *,
    arena: str | Path | None = None,
    trials: int | None = None,
    seed: int = 0,
    protocol: Protocol = PROTOCOL,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Runs one suite (a key of `SUITES`) and returns its record. `trials` replaces
    every trial count of the protocol, so that the record's protocol says what ran."""
    protocol = _with_trials(protocol, trials)
    suite = get_suite(name)
    path = (Path(arena) if arena is not None else builtin_arena(name)) if suite.takes_arena else None
    check_suite(name, path)  # the suite name, the arena file, its home and routes
    return suite.run(path, name, seed, protocol, progress) | {"case": suite.case}
