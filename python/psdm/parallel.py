"""How many threads psdm's Rust work may use, for one block of code.

``with psdm.threads(2): ...`` runs every psdm call made in the block by this Python
thread (training, trials, batched recall) on a pool of two threads; other Python
threads keep their own setting. Without it, one thread per core. Results do not
depend on the number of threads.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from psdm._psdm import get_threads, max_threads, set_threads, threads_in_use

__all__ = ["get_threads", "max_threads", "threads", "threads_in_use"]


@contextmanager
def threads(n: int | None) -> Iterator[None]:
    """Use ``n`` threads (1 to ``max_threads()``; None: one per core) in the block."""
    previous = set_threads(n)
    try:
        yield
    finally:
        set_threads(previous)
