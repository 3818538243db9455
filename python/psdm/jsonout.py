"""JSON as every psdm output writes it: strict (no NaN or Infinity tokens, which
strict parsers reject), one indent."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

import psdm


def dumps(obj: Any, what: str) -> str:
    """`obj` as JSON; a NaN or an infinity anywhere in it is a `psdm.NonFiniteError`
    naming `what`, not a token that strict parsers reject."""
    try:
        return json.dumps(obj, indent=1, allow_nan=False)
    except ValueError:
        raise psdm.NonFiniteError(
            f"{what}: holds NaN or infinity, which JSON cannot carry (a corrupted model file?)"
        ) from None


def rounded(a: Any, digits: int) -> Any:
    """An array as nested lists rounded to `digits`, with NaN and infinities as null
    (what strict JSON can carry)."""
    arr = np.round(np.asarray(a, dtype=float), digits)
    out = arr.astype(object)
    out[~np.isfinite(arr)] = None
    return out.tolist()
