"""User files in and out: atomic writes (a temporary file beside the target, then a
rename), and the check a file passes before it is read."""

from __future__ import annotations

import os
import stat
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any


def write_atomic(path: str | os.PathLike[str], data: bytes | Callable[[IO[bytes]], Any]) -> None:
    """Writes bytes (or whatever ``data(file)`` writes) to ``path``: readers see the old
    file or the complete new one, never a part; on error nothing is left behind. A
    ``path`` that is a symbolic link is written through: the file it points to is
    replaced and the link stays."""
    given = Path(path)
    target = Path(os.path.realpath(given)) if given.is_symlink() else given
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent or ".")
    except OSError as e:  # name the user's path, not the hidden temporary one
        raise type(e)(e.errno, e.strerror, str(given)) from None
    try:
        with os.fdopen(fd, "wb") as f:
            if isinstance(data, bytes):
                f.write(data)
            else:
                data(f)
            f.flush()
            os.fsync(f.fileno())
        # mkstemp makes the file private (0600); give it the usual umask-based mode.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise type(e)(e.errno, e.strerror, str(given)) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def check_regular_file(path: Path, limit: int, what: str, error: Callable[[str], BaseException]) -> int:
    """The size of `path`, which must be a regular file of at most `limit` bytes (a
    FIFO would block the read, a device such as /dev/zero would never end); else
    `error(message)` is raised. A missing file stays the OSError of `stat`."""
    st = path.stat()
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path}: not a regular file (a FIFO, a device or a directory); {what} is read from a file")
    if st.st_size > limit:
        raise error(f"{path}: {st.st_size} bytes, more than {what} may hold ({limit} bytes)")
    return st.st_size


def read_regular_file(path: Path, limit: int, what: str, error: Callable[[str], BaseException]) -> bytes:
    """The bytes of `path`, checked as by `check_regular_file`, read on a thread of
    its own: a stalled network mount can keep a read waiting for as long as it
    likes, and the calling thread then still answers Ctrl-C (KeyboardInterrupt at
    once; the read is abandoned, and its thread ends with the read or with the
    process). A file that grows past `limit` while it is read is `error` too."""
    out: list[bytes] = []
    failed: list[BaseException] = []

    def read() -> None:
        try:
            check_regular_file(path, limit, what, error)
            with path.open("rb") as f:
                out.append(f.read(limit + 1))
        except BaseException as e:  # handed to the caller's thread
            failed.append(e)

    reader = threading.Thread(target=read, name="psdm-read", daemon=True)
    reader.start()
    while reader.is_alive():
        reader.join(0.05)  # a wait the main thread's signal handlers interrupt
    if failed:
        raise failed[0]
    if len(out[0]) > limit:
        raise error(f"{path}: grew past {limit} bytes while it was read")
    return out[0]
