"""How many threads psdm's Rust work may use, for one block of code.

``with psdm.threads(2): ...`` runs every psdm call made in the block by this Python
thread (training, trials, batched recall) on a pool of two threads; other Python
threads keep their own setting. Without it, one thread per core. Results do not
depend on the number of threads.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from typing import TypeVar

from psdm._psdm import clear_stop, get_threads, max_threads, request_stop, set_threads, threads_in_use

__all__ = ["get_threads", "map_threads", "max_threads", "threads", "threads_in_use"]

T = TypeVar("T")
R = TypeVar("R")


@contextmanager
def threads(n: int | None) -> Iterator[None]:
    """Use ``n`` threads (1 to ``max_threads()``; None: one per core) in the block."""
    previous = set_threads(n)
    try:
        yield
    finally:
        set_threads(previous)


def map_threads(fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
    """``[fn(x) for x in items]``, computed on as many Python threads as this
    thread's ``threads`` setting allows (one per core without one), the results in
    the order of ``items``. With more than one, each item's psdm calls run on one
    thread: the cores share the items instead of splitting every call (a fork and
    a join per training step, contended by the other items, cost more than they
    saved). Results do not depend on it. Ctrl-C stops every item's psdm call at
    its next step and raises KeyboardInterrupt here."""
    setting = get_threads()
    workers = max(1, min(len(items), setting or os.cpu_count() or 1))
    inner = 1 if workers > 1 else setting

    def run(x: T) -> R:
        with threads(inner):
            return fn(x)

    with ThreadPoolExecutor(workers) as pool:
        futures = [pool.submit(run, x) for x in items]
        try:
            return [f.result() for f in futures]
        except BaseException:
            request_stop()  # the running calls stop within a step; the rest never start
            for f in futures:
                f.cancel()
            pool.shutdown(wait=True)
            clear_stop()
            raise
