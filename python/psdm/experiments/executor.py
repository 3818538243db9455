"""Where the units of an evaluation run: on this machine's threads (local, the
default) or as Ray tasks (`psdm eval --executor ray`, the [ray] extra), on a
local Ray or on a cluster (`--address`). The units are the same either way:
training one method on an (arena, seed)'s demonstrations, and one batch of trials
(a method on a start set); demonstrations and trained navigators travel through
Ray's object store. The results do not depend on the executor (tested).
docs/scaling.md says how to run on a cluster."""

from __future__ import annotations

import contextvars
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import psdm

#: The executor the suites submit their units to (None: local).
ACTIVE: contextvars.ContextVar[RayExecutor | None] = contextvars.ContextVar("psdm_executor", default=None)

#: A task is retried this many times when its worker dies (Ray's own retry).
RETRIES = 3


class RayExecutor:
    """Submits the units as Ray tasks. Without `address` a local Ray is started
    with `num_cpus` CPUs (default: all); with one, the driver joins that cluster."""

    name = "ray"

    def __init__(self, address: str | None = None, num_cpus: int | None = None):
        try:
            import ray
        except ModuleNotFoundError:
            raise psdm.ParameterError(
                "--executor ray needs the [ray] extra (pip install 'predictive-sdm[ray]')"
            ) from None
        self.ray = ray
        self.started = False
        if not ray.is_initialized():
            ray.init(
                address=address,
                num_cpus=None if address else num_cpus,
                include_dashboard=False,
                log_to_driver=False,
            )
            self.started = True
        self.tasks_done = 0
        self._remote: dict[Callable[..., Any], Any] = {}

    def run(
        self,
        fn: Callable[..., Any],
        calls: Sequence[tuple[Any, ...]],
        on_done: Callable[[int], None] | None = None,
    ) -> list[Any]:
        """``[fn(*args) for args in calls]`` as Ray tasks (retried if a worker dies),
        in the order of `calls`; `on_done(i)` as each finishes."""
        if fn not in self._remote:  # each function is exported to the workers once
            self._remote[fn] = self.ray.remote(max_retries=RETRIES)(fn)
        refs = [self._remote[fn].remote(*args) for args in calls]
        index = {r: i for i, r in enumerate(refs)}
        pending = list(refs)
        while pending:
            done, pending = self.ray.wait(pending, num_returns=1)
            self.tasks_done += 1
            if on_done is not None:
                on_done(index[done[0]])
        return list(self.ray.get(refs))

    def put(self, value: Any) -> Any:
        """`value` in the object store (a reference the tasks take as an argument)."""
        return self.ray.put(value)

    def close(self) -> None:
        if self.started:
            self.ray.shutdown()


@contextmanager
def using(executor: RayExecutor | None) -> Iterator[RayExecutor | None]:
    """The suites run inside this block submit their units to `executor` (None: local)."""
    token = ACTIVE.set(executor)
    try:
        yield executor
    finally:
        ACTIVE.reset(token)
        if executor is not None:
            executor.close()
