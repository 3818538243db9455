"""Reading what a user hands a command: regular files only, of bounded size, and a
document whose content is not what psdm wrote is one error line, not a traceback."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path

from psdm import PsdmError
from psdm.atomic import read_regular_file
from psdm_cli.errors import fail

#: The largest run.json or results.json `show` reads: a results document of every
#: suite over many seeds is a few tens of MB; 512 MiB is far above any.
MAX_DOCUMENT_BYTES = 512 * 2**20


def read_bounded(path: Path, limit: int, what: str) -> str:
    """The text of `path`, which must be a regular file of at most `limit` bytes (a
    FIFO would block, /dev/zero would never end)."""
    try:
        data = read_regular_file(path, limit, what, fail)
    except OSError as e:
        raise fail(f"{path}: {e.strerror or e}") from None
    return data.decode("utf-8")


@contextlib.contextmanager
def malformed(source: Path) -> Iterator[None]:
    """A document that parses as JSON but is not one psdm wrote (keys missing, a
    string where a number goes, numbers out of range) fails wherever it is first
    used; inside this block that is one line naming the file and what was wrong."""
    try:
        yield
    except PsdmError:
        raise  # psdm's own errors already name what is wrong
    except (KeyError, TypeError, IndexError, AttributeError, OverflowError, RecursionError, ValueError) as e:
        detail = str(e).splitlines()[0][:160] if str(e) else ""
        raise fail(f"{source}: not a psdm run.json or results.json ({type(e).__name__}: {detail})") from None
