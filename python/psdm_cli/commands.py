"""The commands. Each is a few lines over functions of the psdm package."""

from __future__ import annotations

import contextlib
import json
import os
import sys
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

import psdm
from psdm.experiments import PROTOCOL
from psdm.experiments.aggregate import AGG_HEADER, aggregate_rows
from psdm.experiments.cache import NavigatorCache, default_dir
from psdm.experiments.evaluate import evaluate as run_evaluation
from psdm.experiments.executor import RayExecutor
from psdm.experiments.methods import methods_for
from psdm.experiments.report import HEADER, several, table_rows, write_results
from psdm.experiments.suites import SUITES, check_suite
from psdm.extras import door
from psdm.jsonout import dumps
from psdm.parallel import max_threads
from psdm.runs import navigate_run, phase_lines, render_document, replay_document, train_navigator
from psdm_cli.errors import check_seed, fail, one_line_errors
from psdm_cli.flags import eval_protocol, parse_seeds
from psdm_cli.inputs import MAX_DOCUMENT_BYTES, malformed, read_bounded
from psdm_cli.limits import NO_LIMITS_HELP, check_limits
from psdm_cli.outputs import all_or_none, check_outputs
from psdm_cli.progress import ProgressLines

QUIET = typer.Option(False, "--quiet", "-q", help="Print nothing but errors.")
JSON = typer.Option(False, "--json", help="Print machine-readable JSON on stdout.")
console = Console(stderr=True)


def _emit(data: dict[str, Any], as_json: bool, quiet: bool, lines: list[str]) -> None:
    if as_json:
        typer.echo(dumps(data, "--json output"))
    elif not quiet:
        for line in lines:
            typer.echo(line)


@one_line_errors
def info(quiet: bool = QUIET, as_json: bool = JSON) -> None:
    """Print the version, the model format version and the defaults."""
    data = {
        "version": psdm.__version__,
        "format_version": psdm.FORMAT_VERSION,
        "memory_defaults": psdm.DEFAULTS,
        "protocol": PROTOCOL.to_dict(),
    }
    lines = [f"psdm {psdm.__version__} (model format {psdm.FORMAT_VERSION})", "memory defaults (Python constructors):"]
    lines += [f"  {k} = {v}" for k, v in psdm.DEFAULTS.items()]
    # What `psdm train` takes without --locations: one location per training pair.
    lines += ["train's defaults: the memory defaults, but locations = one per training pair"]
    protocol = PROTOCOL.to_dict()
    if protocol["locations"] is None:
        protocol["locations"] = "one per training pair"
    names = [m.name for m in methods_for(PROTOCOL)]
    if not protocol["methods"]:
        protocol["methods"] = "every method below"
    lines += ["evaluation protocol:"] + [f"  {k} = {v}" for k, v in protocol.items()]
    lines += ["methods (eval --methods):"] + [f"  {n}" for n in names]
    data["methods"] = names
    _emit(data, as_json, quiet, lines)


@one_line_errors
def arenas(
    show: str | None = typer.Option(None, "--show", help="Print this bundled arena's TOML (to copy and edit)."),
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """List the example arenas that ship with psdm, or print one."""
    if show is not None:
        path = psdm.example_arena_path(show)
        _emit({"name": show, "path": str(path), "toml": path.read_text()}, as_json, quiet, [path.read_text()])
        return
    rows = [{"name": n, "path": str(psdm.example_arena_path(n))} for n in psdm.example_arena_names()]
    _emit({"arenas": rows}, as_json, quiet, [f"{r['name']:<10} {r['path']}" for r in rows])


def _log_suffix(path: Path) -> None:
    if path.suffix.lower() not in (".csv", ".npz"):
        raise fail(f"{path}: a log is written as .csv or .npz")


@one_line_errors
def record(
    arena: Path = typer.Argument(..., help="Arena TOML file."),
    route: str = typer.Option(..., "--route", help="The route the teacher drives."),
    output: Path | None = typer.Option(None, "-o", "--output", help="The log to write (.csv or .npz)."),
    bag: Path | None = typer.Option(
        None,
        "--bag",
        help="Also (or instead) write a ROS 2 bag directory (predictive-sdm[ros]; opens in Foxglove, RViz).",
    ),
    bag_storage: str = typer.Option("mcap", "--bag-storage", help="[--bag] mcap | sqlite3"),
    noise: bool = typer.Option(
        True, "--noise/--no-noise", help="Sensor and actuator noise, and the operator's wander."
    ),
    seed: int = typer.Option(0, "--seed", help="Noise seed."),
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """The teacher drives a route: the teleoperation log."""
    check_seed(seed)
    if output is None and bag is None:
        raise fail("record: give -o LOG, --bag DIR, or both")
    if output is not None:
        _log_suffix(output)
    if bag is not None:
        if bag_storage not in ("mcap", "sqlite3"):
            raise fail(f"--bag-storage {bag_storage!r}: expected mcap or sqlite3")
        if bag.exists():
            raise fail(f"{bag}: exists; a bag is written as a new directory")
        bags = door("ros")
    check_outputs([arena], [("-o", output), ("--bag", bag)])
    a = psdm.Arena.load(arena)
    demo = a.record(route, noise=noise, seed=seed)
    with all_or_none([output, bag]):
        if output is not None:
            psdm.save_log(demo, output)
        if bag is not None:
            bags.write_bag([demo], bag, storage=bag_storage, robot=a)
    if not demo.reached_goal and not (quiet or as_json):
        console.print(f"warning: the teacher did not reach the goal of route {route!r} ({len(demo)} steps)")
    data = {
        "output": None if output is None else str(output),
        "bag": None if bag is None else str(bag),
        "route": route,
        "steps": len(demo),
        "reached_goal": demo.reached_goal,
    }
    where = " and ".join(str(p) for p in (output, bag) if p is not None)
    _emit(data, as_json, quiet, [f"recorded route {route!r}: {len(demo)} steps -> {where}"])


@one_line_errors
def train(
    arena: Path | None = typer.Argument(None, help="Arena TOML file: the teacher records its routes."),
    log: list[Path] = typer.Option([], "--log", help="Train from teleoperation logs (.csv/.npz) instead."),
    bag: list[Path] = typer.Option(
        [], "--bag", help="Train from ROS 1/2 bags instead (predictive-sdm[ros]; docs/ecosystem.md)."
    ),
    perception_topic: str | None = typer.Option(
        None,
        "--perception-topic",
        help="[--bag] A Float32/Float64MultiArray topic of the perception's values, or a LaserScan for a "
        "--robot whose perception is its scanner's.",
    ),
    perception_topics: str | None = typer.Option(
        None, "--perception-topics", help="[--bag] 16 comma-separated Illuminance/Range topics, stacked in order."
    ),
    motor_topic: str | None = typer.Option(
        None,
        "--motor-topic",
        help="[--bag] An AckermannDriveStamped, Twist or TwistStamped topic (no topic given: psdm's own, /psdm/...).",
    ),
    pose_topic: str | None = typer.Option(
        None, "--pose-topic", help="[--bag] A PoseStamped or Odometry topic (optional)."
    ),
    robot: Path | None = typer.Option(
        None,
        "--robot",
        help="[--bag] An arena file whose [robot] table is the bag's robot (default: the seed's car).",
    ),
    wheelbase: float | None = typer.Option(
        None, "--wheelbase", help="[--bag] Axle distance (m), to turn a Twist's yaw rate into steering."
    ),
    split_gap: float | None = typer.Option(
        None,
        "--split-gap",
        help="[--bag] Start a new demonstration at gaps longer than this (s; default: one per bag).",
    ),
    output: Path = typer.Option(..., "-o", "--output", help="The model file to write."),
    routes: str | None = typer.Option(None, "--routes", help="Comma-separated route names (default: all)."),
    memory: str = typer.Option("predictive", "--memory", help="self-organizing | predictive | nearest-neighbour"),
    locations: int | None = typer.Option(
        None, "--locations", help="Number of memory locations \\[SDMs; default: one per training pair]"
    ),
    history: int | None = typer.Option(
        None, "--history", help=f"History length \\[predictive; default: {psdm.DEFAULTS['history']}]"
    ),
    epochs: int = typer.Option(PROTOCOL.epochs, "--epochs", help="Passes over the demonstrations."),
    temperature_start: float | None = typer.Option(
        None, "--temperature-start", help=f"\\[SDMs; default: {psdm.DEFAULTS['temperature_start']}]"
    ),
    temperature_end: float | None = typer.Option(
        None, "--temperature-end", help=f"\\[SDMs; default: {psdm.DEFAULTS['temperature_end']}]"
    ),
    schedule: str | None = typer.Option(
        None, "--schedule", help=f"geometric | linear \\[SDMs; default: {psdm.DEFAULTS['schedule']}]"
    ),
    beta: float | None = typer.Option(
        None, "--beta", help=f"Motor gain of eq. 4, in (0, 1) \\[SDMs; default: {psdm.DEFAULTS['beta']}]"
    ),
    gamma: str | None = typer.Option(
        None, "--gamma", help="uniform | learned | comma-separated weights \\[predictive; default: uniform]"
    ),
    demos_per_route: int | None = typer.Option(
        None,
        "--demos-per-route",
        help=f"\\[ARENA] Teacher recordings per route \\[default: {PROTOCOL.demos_per_route}].",
    ),
    seed: int = typer.Option(0, "--seed", help="Seed of the memory and of the recordings."),
    context_lag: int = typer.Option(
        0, "--context-lag", help="Address with the perception and the one N steps back (0: perception alone)."
    ),
    destination: str | None = typer.Option(
        None,
        "--destination",
        help="belief | goal | graph | recognise: a destination code in the address, inferred by the route "
        "belief from the perceptions alone, told by `navigate --goal` (goal; graph also plans over the "
        "demonstrations), or recognised from the first 3 s and held (default: none, the seed's navigator).",
    ),
    no_limits: bool = typer.Option(False, "--no-limits", help=NO_LIMITS_HELP),
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """Train a navigator (memory + scalers) on an arena's routes or on logs."""
    check_seed(seed)
    check_limits(
        {"--epochs": epochs, "--demos-per-route": demos_per_route, "--locations": locations, "--history": history},
        lifted=no_limits,
    )
    if sum((arena is not None, bool(log), bool(bag))) != 1:
        raise fail("train: give one of an ARENA, --log FILE... or --bag PATH...")
    if arena is None:  # the teacher's options mean nothing without an arena to drive
        for flag, value in (("--routes", routes), ("--demos-per-route", demos_per_route)):
            if value is not None:
                raise fail(f"train: {flag} goes with an ARENA (the teacher's recordings), not with --log or --bag")
    bag_options = None
    if bag:
        bag_options = {
            "perception_topic": perception_topic,
            "perception_topics": perception_topics.split(",") if perception_topics else None,
            "motor_topic": motor_topic,
            "pose_topic": pose_topic,
            "wheelbase_m": wheelbase,
            "split_gap_s": split_gap,
            "robot": None if robot is None else psdm.Arena.load(robot),
        }
    elif any(
        v is not None
        for v in (perception_topic, perception_topics, motor_topic, pose_topic, wheelbase, split_gap, robot)
    ):
        raise fail("train: the topic, --robot, --wheelbase and --split-gap options go with --bag")
    check_outputs([arena, *log, *bag], [("-o", output)])
    # The phases on a terminal (recording, training, measuring), on stderr.
    shown = not (quiet or as_json)
    live = console.is_terminal and shown
    plain = ProgressLines("train", sys.stderr) if shown and not live else None
    with (
        console.status("train") if live else contextlib.nullcontext() as status,
        plain if plain is not None else contextlib.nullcontext(),
    ):
        summary = train_navigator(
            output,
            arena=arena,
            logs=log,
            bags=bag,
            bag_options=bag_options,
            routes=routes.split(",") if routes else None,
            memory=memory,
            locations=locations,
            history=history,
            epochs=epochs,
            temperature_start=temperature_start,
            temperature_end=temperature_end,
            schedule=schedule,
            beta=beta,
            gamma=gamma,
            demos_per_route=PROTOCOL.demos_per_route if demos_per_route is None else demos_per_route,
            seed=seed,
            context_lag=context_lag,
            destination=destination,
            progress=status.update if status is not None else (plain.phase if plain is not None else None),
        )
    if not (quiet or as_json):
        for note in summary["notes"]:
            console.print(f"note: {note}", markup=False, highlight=False)
    lines = [
        f"trained {summary['memory']} on {summary['demonstrations']} demonstrations, {summary['steps']} steps",
        f"  final temperature {summary['temperature']}, training error (RMS) {summary['training_error']:.4f}",
        f"  -> {output}",
    ]
    _emit(summary, as_json, quiet, lines)


def _pose(text: str) -> tuple[float, float, float]:
    try:
        x, y, h = (float(v) for v in text.split(","))
    except ValueError:
        raise fail(f"--start {text!r}: expected x,y,heading (metres, metres, radians)") from None
    return (x, y, h)


def _check_writable(path: Path | None, *, create_dirs: bool = False) -> None:
    """Fails before any work if `path` could not be written: its directory must
    exist and be writable (with `create_dirs`, its nearest existing parent)."""
    if path is None:
        return
    parent = path.parent
    while create_dirs and not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise fail(f"{path}: cannot be written ({parent} is not a directory)")
    if not os.access(parent, os.W_OK):
        raise fail(f"{path}: cannot be written ({parent} is not writable)")


@one_line_errors
def navigate(
    model: Path = typer.Argument(..., help="A model file written by `psdm train`."),
    arena: Path = typer.Argument(..., help="Arena TOML file."),
    start: str = typer.Option(..., "--start", help="x,y,heading in metres and radians."),
    output: Path = typer.Option(..., "-o", "--output", help="The run's JSON."),
    goal: str | None = typer.Option(
        None, "--goal", help="A route name or 'home' (default: home, else the route whose start is nearest)."
    ),
    max_steps: int | None = typer.Option(None, "--max-steps", help="Step limit (default: the arena's)."),
    seed: int = typer.Option(0, "--seed", help="Noise seed."),
    noise: bool = typer.Option(True, "--noise/--no-noise", help="Sensor and actuator noise."),
    svg: Path | None = typer.Option(None, "--svg", help="Also draw the run."),
    rerun: Path | None = typer.Option(
        None, "--rerun", help="Also write a Rerun recording (.rrd; predictive-sdm[rerun])."
    ),
    html_out: Path | None = typer.Option(None, "--html", help="Also write an animated replay (one HTML file)."),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="Also print the time in each behaviour, by phase."),
    no_limits: bool = typer.Option(False, "--no-limits", help=NO_LIMITS_HELP),
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """One trial of a trained navigator; prints the outcome."""
    check_seed(seed)
    check_limits({"--max-steps": max_steps}, lifted=no_limits)
    if max_steps is not None and max_steps < 1:
        raise fail(f"--max-steps {max_steps}: expected an integer >= 1")
    for path in (output, svg, rerun, html_out):
        _check_writable(path)
    check_outputs([model, arena], [("-o", output), ("--svg", svg), ("--rerun", rerun), ("--html", html_out)])
    recording = door("rerun") if rerun is not None else None
    run = navigate_run(model, arena, _pose(start), goal=goal, max_steps=max_steps, seed=seed if noise else None)
    text = dumps(run, str(output))
    # All outputs or none: the figure and the recording first, removed again if the run cannot be written.
    with all_or_none([svg, html_out, rerun, output]):
        if svg is not None:
            psdm.save_svg(render_document(run), svg)
        if html_out is not None:
            replay_document(run, html_out)
        if recording is not None and rerun is not None:
            recording.write_run(run, rerun)
        psdm.atomic.write_atomic(output, text.encode())
    m = run["metrics"]
    lines = [run["goal_chosen"]] if run["goal_chosen"] else []
    lines += [f"{m['outcome']} after {m['steps']} steps ({m['time_secs']:.1f} s), {m['collisions']} collisions"]
    lines += [f"wrote {p}" for p in (output, svg, rerun, html_out) if p is not None]
    if verbose:
        lines += phase_lines(run)
    _emit(m, as_json, quiet, lines)


@one_line_errors
def evaluate(
    suite: str = typer.Option("aliasing", "--suite", help="homing | aliasing | sweep | branching | one-one | all"),
    output: Path = typer.Option(
        Path("results"), "-o", "--output", help="Directory for results.json, figures, summary.md."
    ),
    arena: list[Path] = typer.Option(
        [], "--arena", help="Run the suite's protocol on your own arena file (repeat for several)."
    ),
    trials: int | None = typer.Option(None, "--trials", help="Trials per start set / route (default: the protocol's)."),
    seed: int = typer.Option(0, "--seed", help="Seed of recordings, start poses, noise and memories."),
    seeds: str | None = typer.Option(
        None, "--seeds", help="Several seeds, each a full run (0-4, 0,2,7 or 0-2,9); replaces --seed."
    ),
    cache: Path | None = typer.Option(
        None, "--cache", help="Keep trained navigators here and reuse them \\[default: the user's cache directory]."
    ),
    no_cache: bool = typer.Option(False, "--no-cache", help="Train every method afresh (no cache read or written)."),
    executor: str = typer.Option(
        "local",
        "--executor",
        help="local (this machine's threads) | ray (Ray tasks; predictive-sdm\\[ray]; docs/scaling.md).",
    ),
    address: str | None = typer.Option(
        None, "--address", help="\\[ray] An existing Ray cluster (ray start --head); default: start a local Ray."
    ),
    jobs: int | None = typer.Option(None, "--jobs", help="Threads (default: all cores)."),
    methods: str | None = typer.Option(
        None, "--methods", help="Comma-separated method names to run (default: all; `psdm info` lists them)."
    ),
    demos_per_route: int | None = typer.Option(
        None,
        "--demos-per-route",
        help=f"Teacher recordings per route \\[default: {PROTOCOL.demos_per_route}]; changes the protocol.",
    ),
    locations: int | None = typer.Option(
        None, "--locations", help="Locations of every SDM \\[default: one per training pair]; changes the protocol."
    ),
    epochs: int | None = typer.Option(
        None, "--epochs", help=f"Training passes of every SDM \\[default: {PROTOCOL.epochs}]; changes the protocol."
    ),
    no_limits: bool = typer.Option(False, "--no-limits", help=NO_LIMITS_HELP),
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """Run an evaluation suite and write DIR/results.json, DIR/*.svg and DIR/summary.md.
    The options after --jobs change the protocol; results.json records the protocol used."""
    check_seed(seed)
    seed_list = parse_seeds(seeds) if seeds is not None else [seed]
    limits = {"--trials": trials, "--seeds": len(seed_list), "--arena": len(arena), "--epochs": epochs}
    check_limits(limits | {"--demos-per-route": demos_per_route, "--locations": locations}, lifted=no_limits)
    store = _eval_cache(cache, no_cache)
    names = _eval_checks(suite, output, arena, executor, address, jobs, trials)
    protocol, overrides = eval_protocol(
        methods=methods, demos_per_route=demos_per_route, locations=locations, epochs=epochs
    )
    if store is not None and not (quiet or as_json):
        console.print(f"cache: {store.root} (--no-cache trains afresh)", markup=False, highlight=False, soft_wrap=True)
    command = f"psdm eval --suite {suite}" + "".join(f" --arena {a}" for a in arena)
    command += f" --trials {trials}" if trials is not None else ""
    command += f" --seeds {seeds}" if seeds is not None else f" --seed {seed}"
    command += (f" --jobs {jobs}" if jobs is not None else "") + overrides
    command += (" --no-cache" if no_cache else "") + (f" --executor {executor}" if executor != "local" else "")
    # A local Ray gets --jobs CPUs (default: all); on a cluster, the cluster's.
    ray_executor = RayExecutor(address=address, num_cpus=jobs) if executor == "ray" else None
    with _eval_progress(quiet or as_json) as bar:
        doc = run_evaluation(
            names,
            arenas=arena,
            seeds=seed_list,
            trials=trials,
            protocol=protocol,
            cache=store,
            executor=ray_executor,
            jobs=jobs,
            progress=bar,
            command=command,
        )
    write_results(doc, output)
    _eval_report(doc, output, store, quiet=quiet, as_json=as_json)


def _eval_cache(cache: Path | None, no_cache: bool) -> NavigatorCache | None:
    """--cache DIR, else the default directory unless --no-cache or PSDM_CACHE=off (the tests set it)."""
    if no_cache and cache is not None:
        raise fail("eval: --cache DIR and --no-cache cannot go together")
    env_cache = os.environ.get("PSDM_CACHE", "")
    if env_cache not in ("", "off"):
        raise fail(f"PSDM_CACHE={env_cache!r}: expected 'off' (PSDM_CACHE_DIR=PATH or --cache PATH sets the directory)")
    if cache is not None:
        return NavigatorCache(cache)
    return None if no_cache or env_cache == "off" else NavigatorCache(default_dir())


def _eval_checks(
    suite: str,
    output: Path,
    arena: list[Path],
    executor: str,
    address: str | None,
    jobs: int | None,
    trials: int | None,
) -> list[str]:
    """eval's options, checked before any work, each error naming its flag; the suites to run."""
    if executor not in ("local", "ray"):
        raise fail(f"--executor {executor!r}: expected local or ray")
    if address is not None and executor != "ray":
        raise fail("--address goes with --executor ray")
    if output.exists() and not output.is_dir():
        raise fail(f"-o {output}: exists and is not a directory")
    _check_writable(output / "results.json", create_dirs=True)
    check_outputs(arena or [], [("-o", output / "results.json"), ("-o", output / "summary.md")])
    names = list(SUITES) if suite == "all" else [suite]
    if any(n not in SUITES for n in names):
        raise fail(f"--suite {suite!r}: expected {', '.join(SUITES)} or all")
    if jobs is not None:
        # More threads than four per core only thrash (and 10,000 froze the machine).
        most = max_threads()
        if not 1 <= jobs <= most:
            raise fail(f"--jobs {jobs}: expected an integer from 1 to {most} (4 per core on this machine)")
    arenas: list[Path | None] = list(dict.fromkeys(arena)) or [None]
    for n in names:  # validate everything before any work
        for a in arenas:
            check_suite(n, a)  # the sweep takes no arena and ignores it
    if trials is not None and trials < 1:
        raise fail(f"--trials {trials}: expected an integer >= 1")
    return names


def _eval_report(
    doc: dict[str, Any], output: Path, store: NavigatorCache | None, *, quiet: bool, as_json: bool
) -> None:
    """What eval prints once it has written its results: JSON, or the tables and one line."""
    if as_json:
        keys = ("method", "start_set", "n", "success_rate", "wrong_goal_rate", "spl")
        rows = [
            {"suite": s["suite"]}
            | {k: r[k] for k in keys}
            | ({"shared_length_m": r["shared_length_m"]} if "shared_length_m" in r else {})
            for s in doc["suites"]
            for r in s["results"]
        ]
        aggregates = doc["aggregates"] if several(doc) else []
        summary = {"output": str(output), "elapsed_secs": doc["elapsed_secs"], "results": rows}
        typer.echo(dumps(summary | {"aggregates": aggregates, "cache": doc["cache"]}, "--json output"))
        return
    if quiet:
        return
    out = Console()
    if not out.is_terminal:
        out = Console(width=160)  # a pipe or a file: no need to squeeze the table
    for s in doc["suites"]:
        table = Table(title=f"{s['suite']} ({s.get('arena', {}).get('name', 'fork arenas')}, seed {s['seed']})")
        for h in HEADER:
            table.add_column(h)
        for row in table_rows(s):
            table.add_row(*row)
        out.print(table)
    if several(doc):
        table = Table(title="over seeds and arenas (pooled successes, Wilson interval)")
        for h in AGG_HEADER:
            table.add_column(h)
        for row in aggregate_rows(doc["aggregates"]):
            table.add_row(*row)
        out.print(table)
    cached = (
        ""
        if store is None
        else f"; {store.hits} trained navigators from the cache, {store.misses} trained (cache: {store.root})"
    )
    typer.echo(
        f"wrote {output}/results.json, summary.md and {len(doc['figures'])} figures in {doc['elapsed_secs']:.0f} s"
        + cached
    )


def _eval_progress(silent: bool) -> Progress | ProgressLines:
    """eval's progress: a live bar on a terminal, plain lines elsewhere, none when silent."""
    if not silent and not console.is_terminal:
        return ProgressLines("eval", sys.stderr)
    return Progress(
        TextColumn("{task.description:<28}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        disable=silent,
    )


@one_line_errors
def show(
    source: Path = typer.Argument(..., help="A run.json (psdm navigate) or results.json (psdm eval)."),
    output: Path | None = typer.Option(None, "-o", "--output", help="The SVG to write."),
    rerun: Path | None = typer.Option(
        None,
        "--rerun",
        help="For run.json: write a Rerun recording (.rrd; predictive-sdm[rerun]) instead of, or with, the SVG.",
    ),
    html_out: Path | None = typer.Option(
        None,
        "--html",
        help="Write an animated replay (one HTML file) of the run, or of one trajectory of results.json.",
    ),
    trajectory: int = typer.Option(
        0, "--trajectory", help="For results.json --html: which of the method's kept trajectories (from 0)."
    ),
    suite: str | None = typer.Option(None, "--suite", help="For results.json: which suite (default: the first)."),
    method: str | None = typer.Option(None, "--method", help="For results.json: which method (default: the best)."),
    chart: bool = typer.Option(
        False, "--chart", help="For results.json: the suite's success chart instead of a method's trajectories."
    ),
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """Re-render saved results as an SVG figure (or a run as a Rerun recording)."""
    if output is None and rerun is None and html_out is None:
        raise fail("show: give -o SVG, --rerun RRD or --html FILE")
    check_outputs([source], [("-o", output), ("--rerun", rerun), ("--html", html_out)])
    recording = door("rerun") if rerun is not None else None
    try:
        doc = json.loads(read_bounded(source, MAX_DOCUMENT_BYTES, "a run.json or results.json"))
    except json.JSONDecodeError as e:
        raise fail(f"{source}: not JSON ({e})") from None
    except UnicodeDecodeError:
        raise fail(f"{source}: not JSON (a binary file; a model file is drawn by `psdm navigate --svg`)") from None
    except (RecursionError, ValueError) as e:  # nesting too deep; an integer of thousands of digits
        raise fail(f"{source}: not a psdm document ({type(e).__name__}: {str(e).splitlines()[0][:120]})") from None
    if not isinstance(doc, dict):
        raise fail(f"{source}: not a psdm run.json or results.json (a JSON {type(doc).__name__})")
    if rerun is not None and doc.get("kind") != "run":
        raise fail(f"{source}: --rerun records a run (psdm navigate's run.json), not a results document")
    with all_or_none([output, rerun, html_out]), malformed(source):
        if output is not None:
            psdm.save_svg(render_document(doc, suite=suite, method=method, chart=chart), output)
        if recording is not None and rerun is not None:
            recording.write_run(doc, rerun)
        if html_out is not None:
            replay_document(doc, html_out, suite=suite, method=method, trajectory=trajectory)
    kind = "run" if doc.get("kind") == "run" else "results"
    data = {
        "output": None if output is None else str(output),
        "rerun": None if rerun is None else str(rerun),
        "html": None if html_out is None else str(html_out),
        "source": str(source),
        "kind": kind,
        "suite": suite,
        "method": method,
    }
    wrote = " and ".join(str(p) for p in (output, rerun, html_out) if p is not None)
    _emit(data, as_json, quiet, [f"wrote {wrote}"])
