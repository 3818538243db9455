"""The graph navigator from Python and the command line, kidnapping in a batch of
trials, and the told start sets of the aliasing suite (docs/memories.md, "The graph
navigator"; docs/experiments.md)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import tomllib

import psdm
from psdm.experiments import PROTOCOL, run_suite
from psdm.experiments.protocol import Protocol

ROOT = Path(__file__).resolve().parents[1]
ALIASING = ROOT / "python" / "psdm" / "arenas" / "aliasing.toml"
SMALL = ROOT / "tests" / "data" / "small.toml"


@pytest.fixture(scope="module")
def arena() -> psdm.Arena:
    return psdm.Arena.load(ALIASING)


@pytest.fixture(scope="module")
def nav(arena) -> psdm.Navigator:
    demos = [arena.record(r, noise=True, seed=s) for r in arena.route_names for s in range(4)]
    mem = psdm.SelfOrganizingSDM(locations=sum(len(d) for d in demos), input_dim=16, seed=0)
    return psdm.Navigator.fit(mem, demos, destination="graph")


def test_the_landmarks_are_where_the_arena_puts_them(nav):
    """The light fitted on the demonstrations' readings by the sensors' law
    cos(theta)/r^2 lies where the arena file puts it (the physical truth)."""
    light = tomllib.loads(ALIASING.read_text())["light"]["position"]
    lx, ly, intensity = nav.landmarks["light"]
    assert math.hypot(lx - light[0], ly - light[1]) < 0.3
    assert 0.8 < intensity < 1.2  # the arena's default intensity is 1
    assert 1 <= len(nav.landmarks["beacons"]) <= 8
    nodes = nav.graph_nodes
    assert nodes.shape[1] == 3 and len(nodes) > 100
    assert nav.destination == "graph"


def test_a_kidnapping_moves_the_robot_after_its_step(arena, nav):
    starts = np.array([arena.start_pose("A"), arena.start_pose("B")])
    kidnaps = np.array([[30, 5.0, 6.0, 0.5], [0, 0.0, 0.0, 0.0]])  # the second: never
    a, b = psdm.run_trials(arena, nav, starts, goal="A", seeds=3, kidnaps=kidnaps)
    assert np.allclose(a.poses[30], [5.0, 6.0, 0.5])
    assert not np.allclose(b.poses[1:], [0.0, 0.0, 0.0])
    with pytest.raises(psdm.DimensionError, match="kidnaps"):
        psdm.run_trials(arena, nav, starts, goal="A", kidnaps=kidnaps[:1])
    with pytest.raises(psdm.ParameterError, match="kidnap"):
        psdm.run_trials(arena, nav, starts, goal="A", kidnaps=np.array([[5, -3.0, 5.0, 0.0]] * 2))
    with pytest.raises(psdm.ParameterError, match="whole number"):
        psdm.run_trials(arena, nav, starts, goal="A", kidnaps=np.array([[2.5, 5.0, 6.0, 0.0]] * 2))


def test_the_graph_navigator_survives_save_and_load(tmp_path, arena, nav):
    path = tmp_path / "g.psdm"
    nav.save(path)
    back = psdm.Navigator.load(path)
    assert back.destination == "graph"
    assert np.array_equal(back.graph_nodes, nav.graph_nodes)
    assert back.landmarks == nav.landmarks
    start = arena.start_pose("C")
    x = psdm.run_trial(arena, nav, start, goal="C", seed=4)
    y = psdm.run_trial(arena, back, start, goal="C", seed=4)
    assert np.array_equal(x.poses, y.poses)


def test_a_graph_navigator_without_positions_is_refused(arena):
    demos = [arena.record(r, noise=True, seed=1) for r in arena.route_names]
    pairs = [(d.perception, d.motor) for d in demos]
    mem = psdm.SelfOrganizingSDM(locations=200, input_dim=16, seed=0)
    with pytest.raises(psdm.ParameterError):
        psdm.Navigator.fit(mem, pairs, destination="graph")


def run(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "psdm_cli", *map(str, args)], capture_output=True, text=True, check=False
    )


def test_cli_trains_a_graph_navigator_and_navigates_with_it(tmp_path, arena):
    model = tmp_path / "g.psdm"
    fast = ["--locations", "400", "--demos-per-route", "2"]
    r = run("train", ALIASING, "-o", model, "--memory", "self-organizing", "--destination", "graph", "--quiet", *fast)
    assert r.returncode == 0, r.stderr
    assert psdm.Navigator.load(model).destination == "graph"
    out = tmp_path / "run.json"
    start = ",".join(str(v) for v in arena.start_pose("D"))
    r = run("navigate", model, ALIASING, "--start", start, "--goal", "D", "-o", out, "--quiet")
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())["metrics"]["goal"] == "D"


def test_the_told_start_sets_run_for_the_told_methods_only():
    p = Protocol(methods=("nearest-neighbour", "predictive-h8-uniform-goal"), demos_per_route=2)
    doc = run_suite("aliasing", arena=SMALL, trials=2, seed=0, protocol=p)
    sets = {(r["method"], r["start_set"]) for r in doc["results"]}
    assert sets == {
        ("nearest-neighbour", "route-starts"),
        ("predictive-h8-uniform-goal", "route-starts"),
        ("predictive-h8-uniform-goal", "anywhere"),
        ("predictive-h8-uniform-goal", "kidnapped"),
    }
    routes = len(psdm.Arena.load(SMALL).route_names)
    assert all(r["n"] == 2 * routes for r in doc["results"])
    assert doc["told_trials_per_route"] == 2
    assert PROTOCOL.told_trials_per_route == 25


def test_the_run_figure_draws_the_graph(tmp_path, arena, nav):
    """navigate's run.json of a graph navigator carries its nodes; its SVG draws one
    dot per node, and a malformed graph is refused."""
    import xml.etree.ElementTree as ET

    model = tmp_path / "g.psdm"
    nav.save(model)
    out, svg = tmp_path / "run.json", tmp_path / "run.svg"
    start = ",".join(str(v) for v in arena.start_pose("B"))
    r = run("navigate", model, ALIASING, "--start", start, "--goal", "B", "-o", out, "--svg", svg, "--quiet")
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert len(doc["graph_nodes"]) == len(nav.graph_nodes)
    ns = {"s": "http://www.w3.org/2000/svg"}
    (group,) = [g for g in ET.parse(svg).getroot().iter("{http://www.w3.org/2000/svg}g") if g.get("id") == "graph"]
    assert len(group.findall("s:circle", ns)) == len(nav.graph_nodes)
    with pytest.raises(psdm.ParameterError, match="graph"):
        psdm.render_arena(arena, graph=np.array([[np.nan, 1.0]]))


def test_the_replay_shows_where_the_graph_navigator_believes_it_is(tmp_path, arena, nav):
    """A graph navigator's trial records its estimate and its plan at every step
    (TrialResult.estimates, .plans); run.json and the replay page carry them, and
    confident estimates lie near the pose the robot sensed from."""
    res = psdm.run_trial(arena, nav, arena.start_pose("C"), goal="A", other_goals=["B", "D"], seed=3)
    est, plans = res.estimates, res.plans
    assert est.shape == (res.steps, 3) and len(plans) == res.steps
    sure = np.isfinite(est).all(axis=1)
    assert sure.mean() > 0.5
    err = np.hypot(*(est[sure, :2] - res.poses[:-1][sure, :2]).T)
    assert np.median(err) < 0.3, np.median(err)
    assert any(len(p) for p in plans) and all(p.ndim == 2 and p.shape[1] == 2 for p in plans)
    # Where it is sure of itself it has a plan, which starts near where it believes it is.
    near = [len(p) > 0 and np.hypot(*(p[0] - e[:2])) < 1.0 for p, e, s in zip(plans, est, sure, strict=True) if s]
    assert np.mean(near) > 0.8, np.mean(near)
    # A navigator that does not localise itself records none.
    plain = psdm.run_trial(arena, psdm.Teacher(arena, "C"), arena.start_pose("C"), goal="C", seed=3)
    assert plain.estimates is None and plain.plans is None
    # run.json and the replay's data.
    model, out, page = tmp_path / "g.psdm", tmp_path / "run.json", tmp_path / "replay.html"
    nav.save(model)
    start = ",".join(str(v) for v in arena.start_pose("C"))
    r = run("navigate", model, ALIASING, "--start", start, "--goal", "A", "--seed", "3", "-o", out, "--quiet")
    assert r.returncode == 0, r.stderr
    traj = json.loads(out.read_text())["trajectory"]
    assert len(traj["estimates"]) == len(traj["plans"]) == len(traj["behaviours"])
    assert any(e is not None for e in traj["estimates"]) and any(traj["plans"])
    r = run("show", out, "--html", page, "--quiet")
    assert r.returncode == 0, r.stderr
    data = page.read_text()
    assert '"estimates": [' in data.replace('"estimates":[', '"estimates": [') and 'id="localised"' in data
    # In a real browser the estimate ring sits at the estimate and the plan is drawn.
    from test_replay import _browser

    k = next(i for i, e in enumerate(traj["estimates"]) if e is not None and traj["plans"][i])
    browser = _browser()
    try:
        browser.get(page.as_uri())
        browser.execute_script("window.psdmReplay.setStep(arguments[0])", k)
        cx, cy, shown = browser.execute_script(
            "const e = document.getElementById('estimate');"
            "return [+e.getAttribute('cx'), +e.getAttribute('cy'), e.getAttribute('visibility')]"
        )
        want = browser.execute_script(
            "return window.psdmReplay.pixel(arguments[0], arguments[1])", *traj["estimates"][k][:2]
        )
        assert shown == "visible" and abs(cx - want[0]) < 0.5 and abs(cy - want[1]) < 0.5
        points = browser.execute_script("return document.getElementById('plan').getAttribute('points')")
        assert len(points.split()) == 1 + len(traj["plans"][k])
        text = browser.execute_script("return document.getElementById('localised').textContent")
        assert text.startswith("believes it is at")
        assert not [m for m in browser.get_log("browser") if m["level"] == "SEVERE"]
    finally:
        browser.quit()


def test_landmarks_in_the_file_of_a_body_without_light_sensors_are_refused(tmp_path, nav):
    """A laser robot's graph has no landmarks; a file that gives it some is lying."""
    from test_model_file import _rewrite_header

    lidar = psdm.Arena.load(ROOT / "python" / "psdm" / "arenas" / "lidar-aliasing.toml")
    demos = [lidar.record(r, seed=s) for r in lidar.route_names for s in range(2)]
    mem = psdm.SelfOrganizingSDM(locations=200, input_dim=lidar.perception_dim, seed=0)
    laser = psdm.Navigator.fit(mem, demos, destination="graph", layout=lidar.perception_layout)
    assert laser.landmarks is None
    seed_file, laser_file = tmp_path / "seed.psdm", tmp_path / "laser.psdm"
    nav.save(seed_file)
    laser.save(laser_file)

    def graph(data: bytes) -> dict:
        found: dict = {}
        _rewrite_header(data, lambda m: found.update(m["user"]["navigator"]["graph"]))
        return found

    landmarks = graph(seed_file.read_bytes())["landmarks"]
    assert landmarks is not None
    assert psdm.Navigator.load(laser_file).landmarks is None
    laser_file.write_bytes(
        _rewrite_header(laser_file.read_bytes(), lambda m: m["user"]["navigator"]["graph"].update(landmarks=landmarks))
    )
    with pytest.raises(psdm.ModelFileError, match=r"landmarks is given, but perceptions range\[24\] have no"):
        psdm.Navigator.load(laser_file)
