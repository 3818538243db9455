"""`evaluate`: suites over arenas and seeds, as one results document (what `psdm
eval` writes as results.json, without its figures: `write_results` adds them).

    from psdm.experiments import evaluate
    from psdm.experiments.report import write_results
    doc = evaluate(["aliasing"], seeds=range(3), arenas=["my.toml"])
    write_results(doc, Path("results"))

The cache of trained navigators and the executor are arguments, not settings
of the environment: none given, every method is trained afresh on this
machine's threads.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any
from typing import Protocol as Interface

import psdm
from psdm.experiments.cache import NavigatorCache, using
from psdm.experiments.executor import RayExecutor
from psdm.experiments.executor import using as using_executor
from psdm.experiments.protocol import PROTOCOL, Protocol
from psdm.experiments.report import results_document
from psdm.experiments.seeds import SEED_MAX
from psdm.experiments.suites import SUITES, check_suite, run_suite, suite_size


class Bar(Interface):
    """Where `evaluate` reports progress: Rich's `Progress`, or anything with its
    `add_task` and `update` (psdm_cli's plain progress lines)."""

    def add_task(self, description: str, /, *, total: int) -> Any: ...

    def update(self, task: Any, /, *, advance: int = ..., description: str | None = ...) -> None: ...


def evaluate(
    suites: Sequence[str] = ("aliasing",),
    *,
    arenas: Iterable[str | os.PathLike[str]] = (),
    seeds: Iterable[int] = (0,),
    trials: int | None = None,
    protocol: Protocol = PROTOCOL,
    cache: NavigatorCache | None = None,
    executor: RayExecutor | None = None,
    jobs: int | None = None,
    progress: Bar | None = None,
    command: str | None = None,
) -> dict[str, Any]:
    """Runs every suite (`SUITES`; "all" for every one) on every arena (none: each
    suite's example arena; the sweep builds its own) for every seed, and returns
    the results document: one record per (suite, arena, seed), in that order, and
    the aggregates over seeds and arenas.

    `trials` replaces every trial count of `protocol`. `cache`: trained
    navigators are looked up and stored there (a `NavigatorCache`). `executor`:
    a `RayExecutor` runs the recordings, trainings and trial batches as Ray tasks;
    None runs them here, on `jobs` threads (None: all cores). The results do not
    depend on the executor or the threads. `command` is recorded as the
    document's command (default: this call, written out). Everything is checked
    before any work: a bad suite, arena, seed or trial count is a ParameterError
    (an ArenaError for an arena file)."""
    names = list(SUITES) if list(suites) == ["all"] else list(suites)
    unknown = [n for n in names if n not in SUITES]
    if not names or unknown:
        raise psdm.ParameterError(f"suites {unknown or names}: expected some of {', '.join(SUITES)} or ['all']")
    places: list[Path | None] = [Path(a) for a in dict.fromkeys(arenas)] or [None]
    seed_list = list(seeds)
    if not seed_list:
        raise psdm.ParameterError("seeds: expected at least one seed")
    for s in seed_list:
        if not isinstance(s, int) or not 0 <= s <= SEED_MAX:
            raise psdm.ParameterError(f"seed {s!r}: expected an integer from 0 to {SEED_MAX}")
    if trials is not None and trials < 1:
        raise psdm.ParameterError(f"trials = {trials}: expected an integer >= 1")
    for n in names:
        for a in places:
            check_suite(n, a)  # the sweep takes no arena and ignores it
    if command is None:
        command = (
            f"psdm.experiments.evaluate({names!r}, arenas={[str(a) for a in places if a]!r}, "
            f"seeds={seed_list!r}, trials={trials!r})"
        )
    t0 = time.perf_counter()
    records = []
    with psdm.threads(jobs), using(cache), using_executor(executor):
        for n in names:
            here = places if SUITES[n].takes_arena else [None]
            advance = None
            if progress is not None:
                total = sum(suite_size(n, a, trials, protocol) for a in here) * len(seed_list)
                task = progress.add_task(n, total=total)

                def advance(desc: str, k: int, task: Any = task, n: str = n) -> None:
                    progress.update(task, advance=k, description=f"{n}: {desc}")

            for a in here:
                for seed in seed_list:
                    records.append(run_suite(n, arena=a, trials=trials, seed=seed, protocol=protocol, progress=advance))
    return results_document(
        records,
        command=command,
        elapsed_secs=time.perf_counter() - t0,
        cache=None if cache is None else {"dir": str(cache.root), "hits": cache.hits, "misses": cache.misses},
        executor={"name": "local"} if executor is None else {"name": "ray", "tasks": executor.tasks_done},
    )
