"""SVG figures parse as XML and hold the arena, the routes and the paths."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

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
    paths = [e for e in _by_id(root, "trajectories") if e.get("class") in ("navigation", "avoidance", "recovery")]
    assert len(paths) >= 2
    # The home is a house (one closed outline), not a cross like a wrong goal's mark.
    home = list(_by_id(root, "home"))
    assert [e.tag for e in home] == [f"{SVG}path"] and home[0].get("fill") == "white"
    assert home[0].get("d", "").rstrip().endswith("Z")
    _by_id(root, "scale-bar")
    texts = [e.text for e in root.iter("{http://www.w3.org/2000/svg}text")]
    assert "test" in texts and "1 m" in texts and "navigation" in texts
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.svg"]


SVG = "{http://www.w3.org/2000/svg}"


def _classes(root: ET.Element) -> list[str]:
    return [e.get("class", "") for e in root.iter() if e.get("class")]


def test_every_outcome_has_its_own_mark_and_the_legend_names_everything(tmp_path):
    """Issue 15: the end of each path shows its outcome (a wrong goal names the goal
    reached), the legend names every kind of thing drawn, goals and home are labelled."""
    arena = psdm.Arena.load(ARENAS / "aliasing.toml")
    poses = np.array([[1.0, 1.0, 0.0], [2.0, 1.5, 0.0], [3.0, 2.0, 0.0]])
    beh = np.array([0, 0])
    outcomes = [("success", None), ("wrong_goal", "C"), ("timeout", None), ("stuck", None), ("collisions", None)]
    trajectories = [
        {"poses": poses + [0, i, 0], "behaviours": beh, "outcome": o, "reached": r} for i, (o, r) in enumerate(outcomes)
    ]
    path = tmp_path / "fig.svg"
    psdm.save_svg(psdm.render_arena(arena, trajectories=trajectories), path)
    root = ET.parse(path).getroot()
    ends = [c for c in _classes(root) if c.startswith("end ")]
    assert sorted(ends) == sorted(f"end end-{o}" for o, _ in outcomes)
    texts = [e.text for e in root.iter(f"{SVG}text")]
    titles = [e.text for e in root.iter(f"{SVG}title")]
    assert "at C" in texts and "wrong goal: C" in titles
    legend = [e.text for e in _by_id(root, "legend").iter(f"{SVG}text")]
    for item in (
        "navigation",
        "avoidance",
        "recovery",
        "training route",
        "light",
        "IR beacon",
        "goal region",
        "start",
        "success",
        "wrong goal",
        "timeout",
        "stuck",
        "collisions",
    ):
        assert item in legend, item
    for name in arena.route_names:
        assert f"goal {name}" in texts


def test_no_label_runs_outside_the_figure(tmp_path):
    """The homing arena's south_east route starts by the right wall: its label turns left."""
    for name in ("homing.toml", "aliasing.toml", "branching.toml"):
        arena = psdm.Arena.load(ARENAS / name)
        root = ET.fromstring(psdm.render_arena(arena).as_svg())
        width = float(root.get("width"))
        for t in root.iter(f"{SVG}text"):
            x, size = float(t.get("x")), float(t.get("font-size"))
            assert 0 <= x and x + 0.6 * size * len(t.text or "") <= width + 1, (name, t.text, x, width)
            assert float(t.get("y")) >= size - 1, (name, t.text)
        assert "home" in [t.text for t in root.iter(f"{SVG}text")] or arena.home is None
        # Route and goal labels stay inside the arena's right wall.
        x0, _, s = psdm.render.frame_of(arena)
        wall = (arena.size[0] - x0) * s
        for t in _by_id(root, "routes").iter(f"{SVG}text"):
            x, size = float(t.get("x")), float(t.get("font-size"))
            assert x + 0.6 * size * len(t.text or "") <= wall, (name, t.text, x, wall)


def test_method_figures_say_their_success_and_how_many_trials_they_draw():
    from psdm.experiments.report import method_caption

    suite = {
        "results": [
            {"method": "m", "start_set": "route-starts", "success_rate": 0.5, "n": 100},
            {"method": "m", "start_set": "anywhere", "success_rate": 0.25, "n": 40},
            {"method": "other", "start_set": "route-starts", "success_rate": 1.0, "n": 100},
        ]
    }
    caption = method_caption(suite, "m", 12)
    assert caption == "success: route-starts 50% of 100, anywhere 25% of 40; 12 of the 140 trials drawn"
    arena = psdm.Arena.load(ARENAS / "aliasing.toml")
    root = ET.fromstring(psdm.render_arena(arena, caption=caption).as_svg())
    assert _by_id(root, "caption").text == caption
    # The legend grows by the caption's line; the scale bar stays beside the title.
    plain = ET.fromstring(psdm.render_arena(arena).as_svg())
    assert float(root.get("height")) == float(plain.get("height")) + 20
    assert _by_id(root, "scale-bar").get("y1") == _by_id(plain, "scale-bar").get("y1")


def test_start_sets_have_their_own_colours(tmp_path):
    arena = psdm.Arena.load(ARENAS / "homing.toml")
    poses = np.array([[1.0, 1.0, 0.0], [2.0, 1.0, 0.0]])
    ts = [{"poses": poses, "behaviours": [0], "start_set": s} for s in ("near-route", "anywhere")]
    root = ET.fromstring(psdm.render_arena(arena, trajectories=ts).as_svg())
    starts = {e.get("class"): e.get("fill") for e in root.iter() if (e.get("class") or "").startswith("start ")}
    assert set(starts) == {"start start-near-route", "start start-anywhere"}
    assert starts["start start-near-route"] != starts["start start-anywhere"]
    legend = [e.text for e in _by_id(root, "legend").iter(f"{SVG}text")]
    assert "start (near-route)" in legend and "start (anywhere)" in legend


def test_success_chart_draws_each_rate_its_interval_and_the_wrong_goals():
    """Issue 15: per method and start set a bar as long as the success rate, the
    95% interval around its end, the wrong-goal share beside it; the seed's
    methods and those beyond the seed apart."""
    from psdm.experiments.charts import PLOT_W, success_chart

    methods = [
        {"name": "self-organizing", "context_secs": 0.0, "destination": None, "told_goal": False},
        {"name": "predictive-h8-uniform-goal", "context_secs": 0.0, "destination": "goal", "told_goal": True},
    ]
    results = [
        {
            "method": "self-organizing",
            "start_set": "route-starts",
            "n": 20,
            "successes": 10,
            "success_rate": 0.5,
            "success_ci95": [0.3, 0.7],
            "wrong_goal_rate": 0.25,
        },
        {
            "method": "predictive-h8-uniform-goal",
            "start_set": "route-starts",
            "n": 20,
            "successes": 19,
            "success_rate": 0.95,
            "success_ci95": [0.76, 0.99],
            "wrong_goal_rate": 0.0,
        },
    ]
    root = ET.fromstring(success_chart({"suite": "aliasing", "methods": methods, "results": results}).as_svg())
    bars = [e for e in root.iter() if e.get("class") == "success"]
    assert [float(b.get("width")) for b in bars] == pytest.approx([0.5 * PLOT_W, 0.95 * PLOT_W])
    wrong = [e for e in root.iter() if e.get("class") == "wrong-goal"]
    assert len(wrong) == 1 and float(wrong[0].get("width")) == pytest.approx(0.25 * PLOT_W)
    assert float(wrong[0].get("x")) == pytest.approx(float(bars[0].get("x")) + 0.5 * PLOT_W)
    ci = [e for e in root.iter() if e.get("class") == "ci95"]
    x0 = float(bars[0].get("x"))
    ends = (float(ci[0].get("data-x-lo")) - x0, float(ci[0].get("data-x-hi")) - x0)
    assert ends == pytest.approx((0.3 * PLOT_W, 0.7 * PLOT_W), abs=1e-3)
    texts = [e.text for e in root.iter(f"{SVG}text")]
    assert texts.index("the seed's methods") < texts.index("beyond the seed")
    assert "predictive-h8-uniform-goal (told the goal), route-starts" in texts and "50% (10/20)" in texts
