"""Progress where there is no terminal: plain lines on stderr (`psdm eval | tee
log`, a CI job, a batch system). Each line names the command, the phase, the
count done out of the total where there is one, and the elapsed time; a line
comes at most once every `every` seconds, the first and the last always, but
none in the first `first` seconds (and none at all when the command fails in
them). A command that ends with a line still unwritten writes it.

On a terminal the commands draw Rich's live bar or status instead; with --quiet
or --json neither is shown."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from types import TracebackType
from typing import TextIO

#: Seconds between two progress lines.
EVERY_SECS = 5.0
#: No line before this many seconds: bad input is found in that time, and its
#: error is then the only line on stderr (README: one line and exit status 2).
FIRST_SECS = 1.0


@dataclass
class _Task:
    description: str
    done: int
    total: int  # 0: a phase without a count


class ProgressLines:
    """The subset of `rich.progress.Progress` that eval uses (`add_task`,
    `update`), and a `phase` for train, written as rate-limited lines."""

    def __init__(
        self,
        command: str,
        stream: TextIO,
        *,
        every: float = EVERY_SECS,
        first: float = FIRST_SECS,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.command = command
        self.stream = stream
        self.every = every
        self.first = first
        self.clock = clock
        self.t0 = clock()
        self.last: float | None = None
        self.tasks: list[_Task] = []
        self.current: int | None = None
        self.pending = False
        self.lock = threading.Lock()  # the suites train methods on several threads

    def __enter__(self) -> ProgressLines:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if kind is None and self.pending:
            self._write()

    def add_task(self, description: str, /, *, total: int) -> int:
        self.tasks.append(_Task(description, 0, total))
        self.current = len(self.tasks) - 1
        self._tick(force=True)
        return self.current

    def update(self, task: int, /, *, advance: int = 0, description: str | None = None) -> None:
        with self.lock:
            entry = self.tasks[task]
            entry.done += advance
            if description is not None:
                entry.description = description
            self.current = task
            self._tick(force=entry.done >= entry.total > entry.done - advance)  # the last step

    def phase(self, description: str) -> None:
        """A phase without a count (train's recording, training, measuring)."""
        self.tasks.append(_Task(description, 0, 0))
        self.current = len(self.tasks) - 1
        self._tick(force=False)

    def _tick(self, *, force: bool) -> None:
        now = self.clock()
        if now - self.t0 < self.first:
            self.pending = True
        elif force or self.last is None or now - self.last >= self.every:
            self._write()
        else:
            self.pending = True

    def _write(self) -> None:
        if self.current is None:
            return
        task = self.tasks[self.current]
        count = f" {task.done}/{task.total}" if task.total else ""
        elapsed = self.clock() - self.t0
        self.stream.write(f"psdm {self.command}: {task.description}{count} ({elapsed:.0f} s)\n")
        self.stream.flush()
        self.last = self.clock()
        self.pending = False
