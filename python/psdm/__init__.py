"""psdm: predictive sparse distributed memory for learning navigation from demonstration.

The memories (``KanervaSDM``, ``SelfOrganizingSDM``, ``PredictiveSDM``; psdm.memories),
the navigator (psdm.navigation) and the simulator (``Arena``, ``Demonstration``;
psdm.world; ``run_trial``, ``run_trials``, ``Episode``; psdm.trials) are Python
classes over the native handles of ``psdm._psdm``, which compute with the GIL
released. The package adds what is naturally Python: log files (CSV/NPZ), SVG
figures, the replay and the experiments.
"""

from psdm import atomic
from psdm._psdm import (
    DEFAULTS,
    FORMAT_VERSION,
    PERCEPTION_DIM,
    PERCEPTION_LAYOUT,
    ArenaError,
    DimensionError,
    EmptyInputError,
    LogError,
    ModelFileError,
    ModelVersionError,
    NonFiniteError,
    ParameterError,
    PsdmError,
    __version__,
    simd_level,
)
from psdm.examples import example_arena, example_arena_names, example_arena_path
from psdm.logs import load_log, save_log
from psdm.memories import KanervaSDM, NearestNeighbour, PredictiveSDM, SelfOrganizingSDM, load
from psdm.navigation import Navigator, address_dim
from psdm.parallel import threads
from psdm.render import render_arena, save_svg
from psdm.replay import write_replay
from psdm.schema import results_schema
from psdm.trials import Episode, Teacher, TrialResult, run_trial, run_trials
from psdm.world import Arena, Demonstration, Readings

__all__ = [
    "DEFAULTS",
    "FORMAT_VERSION",
    "Arena",
    "ArenaError",
    "Demonstration",
    "DimensionError",
    "EmptyInputError",
    "Episode",
    "KanervaSDM",
    "LogError",
    "ModelFileError",
    "ModelVersionError",
    "Navigator",
    "NearestNeighbour",
    "PERCEPTION_DIM",
    "PERCEPTION_LAYOUT",
    "NonFiniteError",
    "ParameterError",
    "PredictiveSDM",
    "PsdmError",
    "Readings",
    "SelfOrganizingSDM",
    "Teacher",
    "TrialResult",
    "__version__",
    "atomic",
    "example_arena",
    "example_arena_names",
    "example_arena_path",
    "load",
    "load_log",
    "render_arena",
    "results_schema",
    "run_trial",
    "run_trials",
    "address_dim",
    "save_log",
    "save_svg",
    "simd_level",
    "threads",
    "write_replay",
]
