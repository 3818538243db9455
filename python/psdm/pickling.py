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
    perception: np.ndarray, motor: np.ndarray, pose: np.ndarray, time: np.ndarray, route: str | None
) -> Demonstration:
    return Demonstration(perception, motor, pose=pose, time=time, route=route)


def _reduce_demonstration(d: Demonstration) -> tuple[Any, tuple[Any, ...]]:
    return _demonstration_from, (np.array(d.perception), np.array(d.motor), np.array(d.pose), np.array(d.time), d.route)


copyreg.pickle(Navigator, _reduce_navigator)
for _memory in (KanervaSDM, NearestNeighbour, SelfOrganizingSDM, PredictiveSDM):
    copyreg.pickle(_memory, _reduce_memory)
copyreg.pickle(Demonstration, _reduce_demonstration)
