"""Pickling for the objects that cross processes (Ray's object store, joblib):
a Navigator goes through its model file (checksummed, checked on load), a
Demonstration through its arrays. Registered on `import psdm`."""

from __future__ import annotations

import copyreg
import os
import tempfile
from typing import Any

import numpy as np

from psdm._psdm import Demonstration, Navigator


def _navigator_from(blob: bytes) -> Navigator:
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "navigator.psdm")
        with open(path, "wb") as f:
            f.write(blob)
        return Navigator.load(path)


def _reduce_navigator(nav: Navigator) -> tuple[Any, tuple[bytes]]:
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "navigator.psdm")
        nav.save(path)
        with open(path, "rb") as f:
            return _navigator_from, (f.read(),)


def _demonstration_from(
    perception: np.ndarray, motor: np.ndarray, pose: np.ndarray, time: np.ndarray, route: str | None
) -> Demonstration:
    return Demonstration(perception, motor, pose=pose, time=time, route=route)


def _reduce_demonstration(d: Demonstration) -> tuple[Any, tuple[Any, ...]]:
    return _demonstration_from, (np.array(d.perception), np.array(d.motor), np.array(d.pose), np.array(d.time), d.route)


copyreg.pickle(Navigator, _reduce_navigator)
copyreg.pickle(Demonstration, _reduce_demonstration)
