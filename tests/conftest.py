"""Shared fixtures: seeded random demonstrations."""

from __future__ import annotations

import os

import numpy as np
import pytest

# The tests train afresh: no navigator from the user's cache (a test of the cache
# passes --cache DIR).
os.environ.setdefault("PSDM_CACHE", "off")


def random_demo(rng: np.random.Generator, T: int, n: int, k: int):
    """A smooth random walk in perception space with motors that depend on it."""
    P = np.cumsum(rng.normal(scale=0.3, size=(T, n)), axis=0)
    M = np.tanh(P[:, :k] + rng.normal(scale=0.1, size=(T, k)))
    return P, M


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def extra(module: str):
    """Imports an optional extra's module (predictive-sdm[gym], [ros], [rerun], [sklearn]).
    Without it the test is skipped, unless PSDM_EXTRAS=required (the Makefile's
    test target and CI set it), where a missing extra is a failure."""
    import importlib
    import os

    if os.environ.get("PSDM_EXTRAS") == "required":
        return importlib.import_module(module)
    return pytest.importorskip(module)
