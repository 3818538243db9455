"""Pickling for the objects that cross processes (Ray's object store, joblib):
a Navigator or a memory goes through its model file (checksummed, checked on
load), a Demonstration through its arrays. Registered on `import psdm`."""

from __future__ import annotations

import copyreg
import os
import tempfile
from typing import Any

import numpy as np

from psdm._psdm import Demonstration, KanervaSDM, Navigator, NearestNeighbour, PredictiveSDM, SelfOrganizingSDM, load


def _model_bytes(obj: Any) -> bytes:
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "model.psdm")
        obj.save(path)
        with open(path, "rb") as f:
            return f.read()


def _from_bytes(blob: bytes, loader: Any) -> Any:
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "model.psdm")
        with open(path, "wb") as f:
            f.write(blob)
        return loader(path)


def _navigator_from(blob: bytes) -> Navigator:
    return _from_bytes(blob, Navigator.load)  # type: ignore[no-any-return]


def _memory_from(blob: bytes) -> Any:
    return _from_bytes(blob, load)


def _reduce_navigator(nav: Navigator) -> tuple[Any, tuple[bytes]]:
    return _navigator_from, (_model_bytes(nav),)


def _reduce_memory(mem: Any) -> tuple[Any, tuple[bytes]]:
    return _memory_from, (_model_bytes(mem),)


def _demonstration_from(
    perception: np.ndarray,
    motor: np.ndarray,
    pose: np.ndarray,
    time: np.ndarray,
    route: str | None,
    body: dict[str, Any] | None = None,
) -> Demonstration:
    # `body` (the layout, the drive and any raw scans) is absent from pickles of the seed's car.
    b = body or {}
    return Demonstration(
        perception,
        motor,
        pose=pose,
        time=time,
        route=route,
        layout=b.get("layout"),
        drive=b.get("drive", "ackermann"),
        scans=b.get("scans"),
    )


def _reduce_demonstration(d: Demonstration) -> tuple[Any, tuple[Any, ...]]:
    body = {"layout": d.layout, "drive": d.drive, "scans": None if d.scans is None else np.array(d.scans)}
    arrays = (np.array(d.perception), np.array(d.motor), np.array(d.pose), np.array(d.time))
    return _demonstration_from, (*arrays, d.route, body)


copyreg.pickle(Navigator, _reduce_navigator)
for _memory in (KanervaSDM, NearestNeighbour, SelfOrganizingSDM, PredictiveSDM):
    copyreg.pickle(_memory, _reduce_memory)
copyreg.pickle(Demonstration, _reduce_demonstration)
