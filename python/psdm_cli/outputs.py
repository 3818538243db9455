"""A command's output paths, checked before any work: none is one of its inputs or
another of its outputs; and removed again when a later output fails."""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Iterable, Iterator
from pathlib import Path

from psdm_cli.errors import fail


def _same(a: Path, b: Path) -> bool:
    """Whether two paths name one file: through links, or by their resolved paths
    when one does not exist yet."""
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return os.path.realpath(a) == os.path.realpath(b)


def check_outputs(inputs: Iterable[Path | None], outputs: Iterable[tuple[str, Path | None]]) -> None:
    """Fails (exit 2, one line) if an output is an input, or two outputs are one path."""
    ins = [p for p in inputs if p is not None]
    seen: list[tuple[str, Path]] = []
    for flag, out in outputs:
        if out is None:
            continue
        for i in ins:
            if _same(out, i):
                raise fail(f"{flag} {out}: is the input {i}; write the output elsewhere")
        for other_flag, other in seen:
            if _same(out, other):
                raise fail(f"{flag} {out}: is also the {other_flag} output; give each output its own path")
        seen.append((flag, out))


def _identity(p: Path) -> tuple[int, int] | None:
    """What tells whether a path was written: its inode and modification time (an
    atomic write replaces the file, so both change), or None if it does not exist."""
    try:
        st = p.stat()
    except OSError:
        return None
    return st.st_ino, st.st_mtime_ns


@contextlib.contextmanager
def all_or_none(paths: Iterable[Path | None]) -> Iterator[None]:
    """Inside the block the outputs are written one after another; if the block
    fails, every one of them that the block wrote (a bag is a directory) is
    removed, so a failed command leaves no output behind, and a file of an
    earlier run that the block did not reach is kept."""
    before = {p: _identity(p) for p in paths if p is not None and not p.is_symlink()}
    try:
        yield
    except BaseException:
        for p, was in before.items():
            if _identity(p) in (None, was):
                continue
            if p.is_dir():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)
        raise
