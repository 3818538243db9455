"""psdm: predictive sparse distributed memory for learning navigation from demonstration.

The memories (``KanervaSDM``, ``SelfOrganizingSDM``, ``PredictiveSDM``) and the
simulator (``Arena``, ``run_trial``, ``run_trials``, ...) live in the native module
``psdm._psdm``; this package re-exports them with the error tree and adds what is
naturally Python: log files (CSV/NPZ) and SVG figures.
"""

from psdm import (
    atomic,
    pickling,  # noqa: F401  (Navigator and Demonstration pickle)
)
from psdm._psdm import (
    DEFAULTS,
    FORMAT_VERSION,
    PERCEPTION_DIM,
    PERCEPTION_LAYOUT,
    Arena,
    ArenaError,
    Demonstration,
    DimensionError,
    EmptyInputError,
    Episode,
    KanervaSDM,
    LogError,
    ModelFileError,
    ModelVersionError,
    Navigator,
    NearestNeighbour,
    NonFiniteError,
    ParameterError,
    PredictiveSDM,
    PsdmError,
    Readings,
    SelfOrganizingSDM,
    Teacher,
    TrialResult,
    __version__,
    address_dim,
    load,
    run_trial,
    run_trials,
    simd_level,
)
from psdm.examples import example_arena, example_arena_names, example_arena_path
from psdm.logs import load_log, save_log
from psdm.parallel import threads
from psdm.render import render_arena, save_svg
from psdm.replay import write_replay
from psdm.schema import results_schema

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
