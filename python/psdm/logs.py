"""Teleoperation logs on disk: CSV (columns in docs/simulator.md) and NPZ (arrays
``perception``, ``motor``, ``pose`` and optionally ``time``, with the body's
``layout`` (JSON text) and ``drive``; without them, the seed's car)."""

from __future__ import annotations

import io
import json
import os
import zipfile
from pathlib import Path
from typing import Any, Literal, cast

import numpy as np

from psdm._psdm import PERCEPTION_LAYOUT, LogError, PsdmError
from psdm.atomic import read_regular_file, write_atomic
from psdm.world import Demonstration

#: The largest log psdm reads (4 GiB: hours of teleoperation at 100 Hz are a few MB).
MAX_LOG_BYTES = 4 << 30


def _check_npz_shapes(f: Any, p: Path) -> None:
    """Every array's header against the bytes its member holds: a header that claims
    a huge shape would otherwise be allocated before its data is found missing."""
    with zipfile.ZipFile(f) as zf:
        for info in zf.infolist():
            if not info.filename.endswith(".npy"):
                continue
            with zf.open(info) as m:
                version = np.lib.format.read_magic(m)
                read = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
                shape, _, dtype = read(m)
            need = int(np.prod(shape, dtype=object)) * dtype.itemsize
            if need > info.file_size:
                raise LogError(
                    f"{p}: array {info.filename[:-4]!r} claims shape {shape} ({need} bytes) but holds {info.file_size}"
                )
    f.seek(0)


def load_log(path: str | os.PathLike[str]) -> Demonstration:
    """Reads a log written by ``save_log``, ``psdm record`` or a real robot."""
    p = Path(path)
    if p.suffix.lower() not in (".npz", ".csv"):
        raise LogError(f"{p}: unknown log format '{p.suffix}'; expected .csv or .npz")
    # Read on a thread of its own (Ctrl-C answers even on a stalled mount); a missing
    # file stays FileNotFoundError.
    data = read_regular_file(p, MAX_LOG_BYTES, "a log", LogError)
    if p.suffix.lower() == ".npz":
        try:
            with io.BytesIO(data) as f:
                _check_npz_shapes(f, p)
                with np.load(f, allow_pickle=False) as z:
                    missing = [k for k in ("perception", "motor", "pose") if k not in z.files]
                    if missing:
                        raise LogError(f"{p}: missing array(s) {missing}; expected perception, motor, pose")
                    body = {k: str(z[k]) for k in ("layout", "drive") if k in z.files}
                    arrays = {k: np.asarray(z[k], dtype=np.float64) for k in z.files if k not in body}
        except (OSError, ValueError, TypeError, EOFError, zipfile.BadZipFile, MemoryError) as e:
            if isinstance(e, LogError):
                raise
            if isinstance(e, FileNotFoundError):
                raise
            raise LogError(f"{p}: not a readable NPZ file ({e})") from e
        try:
            layout = [tuple(g) for g in json.loads(body["layout"])] if "layout" in body else PERCEPTION_LAYOUT
        except (ValueError, TypeError):
            raise LogError(f"{p}: array 'layout' is not the JSON of [[name, start, stop, unit], ...]") from None
        try:
            return Demonstration(
                arrays["perception"],
                arrays["motor"],
                pose=arrays["pose"],
                time=arrays.get("time"),
                layout=layout,
                # Checked by Demonstration: an unknown drive is an error naming it.
                drive=cast(Literal["ackermann", "differential"], body.get("drive", "ackermann")),
            )
        except PsdmError as e:  # a shape, a length or a non-finite value: name the file
            raise LogError(f"{p}: {e}") from None
    if p.suffix.lower() == ".csv":
        try:
            # utf-8-sig: a byte-order mark (spreadsheets write one) is not part of the first column's name.
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise LogError(f"{p}: not a text CSV file (it holds bytes that are not UTF-8)") from None
        return Demonstration.from_csv(text, str(p))
    raise LogError(f"{p}: unknown log format '{p.suffix}'; expected .csv or .npz")


def save_log(demo: Demonstration, path: str | os.PathLike[str]) -> None:
    """Writes a log atomically, as CSV or NPZ by the file's extension."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".csv":
        write_atomic(p, demo.to_csv().encode())
    elif suffix == ".npz":

        def write(f):  # type: ignore[no-untyped-def]
            np.savez(
                f,
                perception=demo.perception,
                motor=demo.motor,
                pose=demo.pose,
                time=demo.time,
                layout=np.array(json.dumps(demo.layout)),
                drive=np.array(demo.drive),
            )

        write_atomic(p, write)
    else:
        raise LogError(f"{p}: unknown log format '{p.suffix}'; expected .csv or .npz")


def load_bag(path: str | os.PathLike[str], **kw: Any) -> list[Demonstration]:
    """Demonstrations from a ROS bag (the [ros] extra): `psdm.bags.read_bag`'s
    keywords (topics, wheelbase_m, split_gap_s, robot), without its report."""
    from psdm.extras import door

    demos: list[Demonstration] = door("ros").load_bag(path, **kw)
    return demos
