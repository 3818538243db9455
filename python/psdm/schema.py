"""The JSON Schema of `psdm eval`'s results.json (docs/results-format.md), which
ships inside the package so that results can be checked anywhere."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

#: The schema's file (JSON Schema 2020-12).
RESULTS_SCHEMA = Path(__file__).resolve().parent / "results.schema.json"


def results_schema() -> dict[str, Any]:
    """results.json's schema as a dict, for `jsonschema.validate(doc, psdm.results_schema())`."""
    schema: dict[str, Any] = json.loads(RESULTS_SCHEMA.read_text(encoding="utf-8"))
    return schema
