"""SVG figures parse as XML and hold the arena, the routes and the paths."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import psdm

ARENAS = Path(__file__).resolve().parents[1] / "examples" / "arenas"
NS = {"svg": "http://www.w3.org/2000/svg"}


def _by_id(root: ET.Element, ident: str) -> ET.Element:
    found = [e for e in root.iter() if e.get("id", "").endswith(ident)]
    assert found, f"no element with id {ident}"
    return found[0]


def test_svg_has_arena_routes_and_paths(tmp_path):
    arena = psdm.Arena.load(ARENAS / "homing.toml")
    starts = np.array([arena.start_pose(r) for r in arena.route_names[:2]])
    results = psdm.run_trials(arena, psdm.Teacher(arena, "south"), starts, seeds=1, max_steps=80)
    path = tmp_path / "fig.svg"
    psdm.save_svg(psdm.render_arena(arena, trajectories=results, title="test"), path)
    root = ET.parse(path).getroot()
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    assert len(list(_by_id(root, "obstacles"))) == len(arena.obstacles)
    routes = _by_id(root, "routes")
    dashed = [e for e in routes if e.get("stroke-dasharray") == "8,6"]
    assert len(dashed) == len(arena.route_names)
    paths = [e for e in _by_id(root, "trajectories") if e.get("class")]
    assert {e.get("class") for e in paths} <= {"navigation", "avoidance", "recovery"}
    assert len(paths) >= 2
    assert len(list(_by_id(root, "home"))) == 2  # the X
    _by_id(root, "scale-bar")
    texts = [e.text for e in root.iter("{http://www.w3.org/2000/svg}text")]
    assert "test" in texts and "1 m" in texts and "navigation" in texts
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.svg"]
