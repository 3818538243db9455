"""The example arenas that ship inside the package (docs/arena-format.md): the
seed's aliasing figure, a homing arena and a branching one."""

from __future__ import annotations

from pathlib import Path

from psdm._psdm import ParameterError
from psdm.world import Arena

#: The directory of the bundled arena files.
ARENAS = Path(__file__).resolve().parent / "arenas"


def example_arena_names() -> list[str]:
    """The names of the bundled arenas ("aliasing", "branching", "homing")."""
    return sorted(p.stem for p in ARENAS.glob("*.toml"))


def example_arena_path(name: str) -> Path:
    """The file of a bundled arena, for the command line or to copy and edit."""
    path = ARENAS / f"{name}.toml"
    if name not in example_arena_names():
        raise ParameterError(f"example arena {name!r}: expected one of {', '.join(example_arena_names())}")
    return path


def example_arena(name: str) -> Arena:
    """A bundled arena, loaded: `psdm.example_arena("aliasing")`."""
    return Arena.load(example_arena_path(name))
