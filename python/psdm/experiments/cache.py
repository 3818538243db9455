"""Trained navigators kept between evaluations (`psdm eval --cache DIR`, on by
default under the user's cache directory; `--no-cache` trains afresh).

An entry is a navigator's model file named by the hash of everything that decides
the training: the arena (its parsed content), the seed, the demonstrations
themselves (every perception, motor and pose, so a change of the teacher or of the
protocol's recordings is a new key), the method and the protocol fields its
training reads (epochs, locations), the psdm version and a fingerprint of the
compiled extension (so a rebuilt psdm with the same version number does not load
stale navigators). docs/scaling.md says more.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import hashlib
import json
import os
import time
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

import psdm

#: The cache the suites' training uses (None: train every method).
ACTIVE: contextvars.ContextVar[NavigatorCache | None] = contextvars.ContextVar("psdm_cache", default=None)


class CacheWarning(UserWarning):
    """A cache entry could not be used (it is retrained)."""


def default_dir() -> Path:
    """$PSDM_CACHE_DIR, else $XDG_CACHE_HOME/psdm/navigators, else ~/.cache/psdm/navigators."""
    if os.environ.get("PSDM_CACHE_DIR"):
        return Path(os.environ["PSDM_CACHE_DIR"])
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "psdm" / "navigators"


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """The psdm version and the hash of the compiled extension's file."""
    h = hashlib.sha256(psdm.__version__.encode())
    with open(psdm._psdm.__file__, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def arena_hash(arena: psdm.Arena) -> str:
    """A hash of the arena as parsed: its geometry, sources, routes and parameters."""
    parts = {
        "name": arena.name,
        "size": arena.size,
        "floor": [arena.floor_grey, arena.patches],
        "light": arena.light,
        "beacons": arena.beacons,
        "obstacles": [np.asarray(o).tolist() for o in arena.obstacles],
        "routes": {r: arena.waypoints(r).tolist() for r in arena.route_names},
        "home": arena.home,
        "config": arena.config,
    }
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()


def demos_hash(demos: Sequence[psdm.Demonstration]) -> str:
    h = hashlib.sha256()
    for d in demos:
        for a in (d.perception, d.motor, d.pose):
            h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
        h.update(str(d.route).encode())
    return h.hexdigest()


class NavigatorCache:
    """Navigators on disk, one model file per key; writes are atomic (a temporary
    file, then a rename), so evaluations sharing a cache never read half a file."""

    def __init__(self, root: str | os.PathLike[str]):
        self.root = Path(root)
        self.hits = 0
        self.misses = 0

    def key(self, *, arena: str, seed: int, demos: str, method: dict[str, Any], training: dict[str, Any]) -> str:
        what = {"arena": arena, "seed": seed, "demos": demos, "method": method, "training": training}
        what["code"] = code_fingerprint()
        return hashlib.sha256(json.dumps(what, sort_keys=True).encode()).hexdigest()

    def path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.psdm"

    def load(self, key: str) -> tuple[psdm.Navigator, dict[str, Any]] | None:
        """The navigator and its training info, or None (absent, unreadable, or stored
        under another key: then a CacheWarning, and the caller retrains and
        overwrites it)."""
        p = self.path(key)
        if not p.exists():
            self.misses += 1
            return None
        try:
            nav = psdm.Navigator.load(p)
            meta = psdm.Navigator.load_metadata(p)["cache"]
            # An entry holds the key it was stored under: a file copied or moved to
            # another key's place would otherwise serve another method's navigator.
            if meta["key"] != key:
                raise psdm.ModelFileError(f"it was stored under key {str(meta['key'])[:12]}..., not this one")
            info = meta["info"]
            if not isinstance(info, dict):
                raise psdm.ModelFileError(f"{p}: no training info")
        except (psdm.PsdmError, OSError, KeyError, TypeError) as e:
            warnings.warn(f"cache entry {p} is unreadable ({e}); training again", CacheWarning, stacklevel=2)
            self.misses += 1
            return None
        self.hits += 1
        return nav, info

    def store(self, key: str, nav: psdm.Navigator, info: dict[str, Any]) -> None:
        """Writes an entry; a cache that cannot be written (no space, read-only) gives a
        CacheWarning and the evaluation goes on without it."""
        p = self.path(key)
        try:
            p.parent.mkdir(parents=True, exist_ok=True)
            _remove_stale_temporaries(p.parent)
            nav.save(p, metadata={"cache": {"key": key, "info": info, "psdm_version": psdm.__version__}})
        except OSError as e:
            warnings.warn(f"cache entry {p} cannot be written ({e}); going on without it", CacheWarning, stacklevel=2)


#: A temporary file of an atomic write older than this was left by a process that
#: was killed mid-write (kill -9): no write takes an hour.
STALE_SECS = 3600.0


def _remove_stale_temporaries(directory: Path) -> None:
    """Removes the temporaries that killed writers left in a cache directory (the
    hidden ".NAME.tmp-PID-N" of a model file being saved), once they are stale."""
    now = time.time()
    for t in directory.glob(".*.tmp*"):
        with contextlib.suppress(OSError):  # another process may remove it first
            if now - t.stat().st_mtime > STALE_SECS:
                t.unlink()


@contextmanager
def using(cache: NavigatorCache | None) -> Iterator[NavigatorCache | None]:
    """The suites run inside this block train through `cache` (None: no cache)."""
    token = ACTIVE.set(cache)
    try:
        yield cache
    finally:
        ACTIVE.reset(token)
