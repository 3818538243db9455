"""The optional extras' modules, imported when a feature needs one."""

from __future__ import annotations

import importlib
from typing import Any

from psdm._psdm import ParameterError

#: What each door needs, by the extra that brings it (pyproject's optional-dependencies).
DOORS = {"ros": "psdm.bags", "rerun": "psdm.rerun", "gym": "psdm.gym", "sklearn": "psdm.sklearn"}


def door(extra: str) -> Any:
    """The module of an extra's door (`psdm.bags` for "ros", ...), or a ParameterError
    saying which extra to install when its dependency is missing."""
    try:
        return importlib.import_module(DOORS[extra])
    except ModuleNotFoundError as e:
        raise ParameterError(
            f"this needs the [{extra}] extra (pip install 'predictive-sdm[{extra}]'): {e.name} is missing"
        ) from None
