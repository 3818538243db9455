"""The documented defaults are the defaults in force."""

from __future__ import annotations

import json
import re
from pathlib import Path

import psdm

DOCS = Path(__file__).resolve().parents[1] / "docs"
MINIMAL = 'name = "m"\n[arena]\nsize = [1.0, 1.0]\n[light]\nposition = [0.5, 0.5]\n'


def _documented(section: str) -> dict[str, object]:
    text = (DOCS / "arena-format.md").read_text()
    body = text.split(f"### `[{section}]`", 1)[1].split("###", 1)[0]
    rows = re.findall(r"^\| `(\w+)` \| ([^|]+) \|", body, flags=re.M)
    return {k: json.loads(v.strip()) for k, v in rows}


def test_arena_format_lists_every_parameter_with_its_default():
    config = psdm.Arena.from_toml(MINIMAL).config
    for section, values in config.items():
        documented = _documented(section)
        assert set(documented) == set(values), section
        for key, value in values.items():
            assert documented[key] == value, f"[{section}] {key}: docs {documented[key]} != {value}"
