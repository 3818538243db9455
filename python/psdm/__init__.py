"""psdm: predictive sparse distributed memory for learning navigation from demonstration.

The memories (``KanervaSDM``, ``SelfOrganizingSDM``, ``PredictiveSDM``) live in the
native module ``psdm._psdm``; this package re-exports them with the error tree.
"""

from psdm._psdm import (
    DEFAULTS,
    FORMAT_VERSION,
    DimensionError,
    EmptyInputError,
    KanervaSDM,
    ModelFileError,
    ModelVersionError,
    NonFiniteError,
    ParameterError,
    PredictiveSDM,
    PsdmError,
    SelfOrganizingSDM,
    __version__,
    load,
)

__all__ = [
    "DEFAULTS",
    "FORMAT_VERSION",
    "DimensionError",
    "EmptyInputError",
    "KanervaSDM",
    "ModelFileError",
    "ModelVersionError",
    "NonFiniteError",
    "ParameterError",
    "PredictiveSDM",
    "PsdmError",
    "SelfOrganizingSDM",
    "__version__",
    "load",
]
