"""The destination navigator: the route belief checked step by step against a numpy
transcription of its equations (docs/memories.md), goal-mode behaviour, the model
file, and the command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import psdm

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "data" / "small.toml"
BRANCHING = ROOT / "python" / "psdm" / "arenas" / "branching.toml"


@pytest.fixture(scope="module")
def arena() -> psdm.Arena:
    return psdm.Arena.load(BRANCHING)


@pytest.fixture(scope="module")
def demos(arena) -> list[psdm.Demonstration]:
    return [arena.record(r, noise=True, seed=s) for r in arena.route_names for s in (1, 2, 3)]


def fit(demos, destination, locations=200):
    mem = psdm.SelfOrganizingSDM(locations=locations, input_dim=16, seed=0)
    return psdm.Navigator.fit(mem, demos, epochs=1, destination=destination)


def reference_belief(nav, demos, perceptions, *, allowed=None, cap=10.0):
    """Independent transcription of the route belief: the destinations grouped by
    final position, the leave-one-out noise floor, and the clipped score update."""
    scale = lambda p: (p - nav.perception_center) / nav.perception_scale  # noqa: E731
    centers = np.array([c for _, c in nav.destinations])
    group = [int(np.argmin(np.hypot(*(centers - d.pose[-1, :2]).T))) for d in demos]
    q = [scale(d.perception) for d in demos]
    loo = []
    for i, qi in enumerate(q):
        others = [q[j] for j in range(len(q)) if j != i and group[j] == group[i]]
        if others:
            o = np.concatenate(others)
            loo.append(np.sqrt(((qi[:, None, :] - o[None]) ** 2).sum(-1).min(1)))
    dist = np.sort(np.concatenate(loo))
    tau = dist[int(np.ceil(0.9 * len(dist))) - 1]
    assert tau == pytest.approx(nav.noise_floor, rel=1e-12)
    index = [np.concatenate([q[i] for i in range(len(q)) if group[i] == g]) for g in range(len(centers))]
    s = np.array([0.0 if allowed is None or g in allowed else -np.inf for g in range(len(centers))])
    out = []
    for p in scale(perceptions):
        r = np.array([np.sqrt(((ix - p) ** 2).sum(1).min()) for ix in index])
        u = s - np.minimum(1.0, np.maximum(0.0, r - tau) / tau)
        s = np.where(np.isfinite(u), np.maximum(-cap, u - u[np.isfinite(u)].max()), -np.inf)
        e = np.exp(s)
        out.append(e / e.sum())
    return np.array(out)


def test_destinations_are_where_the_demonstrations_end(arena, demos):
    nav = fit(demos, "belief")
    assert nav.destination == "belief"
    names = [n for n, _ in nav.destinations]
    assert names == ["A", "B", "C"]
    for name, (x, y) in nav.destinations:
        gx, gy, r = arena.goal(name)
        assert np.hypot(x - gx, y - gy) <= r  # the teacher drives into the goal
    homing = psdm.Arena.load(ROOT / "python" / "psdm" / "arenas" / "homing.toml")
    home_demos = [homing.record(r, noise=True, seed=1) for r in homing.route_names]
    one = fit(home_demos, "belief")
    assert len(one.destinations) == 1  # many routes, one home


def test_belief_matches_numpy_along_a_trial(arena, demos):
    nav = fit(demos, "belief")
    res = psdm.run_trial(arena, nav, arena.start_pose("C"), goal="C", other_goals=["A", "B"], seed=4)
    assert res.beliefs is not None and res.beliefs.shape == (res.steps, 3)
    want = reference_belief(nav, demos, res.perceptions)
    np.testing.assert_allclose(res.beliefs, want, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.beliefs.sum(axis=1), 1.0)


def test_a_goal_restricts_the_belief(arena, demos):
    nav = fit(demos, "goal")
    res = psdm.run_trial(arena, nav, arena.start_pose("B"), goal="B", other_goals=["A", "C"], seed=5)
    b = res.beliefs
    assert b is not None and np.all(b[:, 1] == 1.0) and np.all(b[:, [0, 2]] == 0.0)
    want = reference_belief(nav, demos, res.perceptions, allowed={1})
    np.testing.assert_allclose(b, want, rtol=1e-9, atol=1e-12)


def test_goal_mode_needs_a_goal_it_knows(arena, demos):
    nav = fit(demos, "goal")
    p = demos[0].perception[0]
    with pytest.raises(psdm.ParameterError, match="told the goal"):
        nav.act(p)
    with pytest.raises(psdm.ParameterError, match="no demonstration ends"):
        nav.set_goal((5.0, 7.5, 0.3))
    with pytest.raises(psdm.ParameterError, match="no demonstration ends"):
        psdm.run_trial(arena, nav, arena.start_pose("A"), goal=(5.0, 7.5, 0.3), seed=1)
    nav.set_goal(arena.goal("A"))
    assert nav.act(p).shape == (2,)


def test_told_the_goal_it_takes_its_branch_from_a_shared_start(arena):
    """From one start, the told navigator reaches each goal; the one that is not
    told cannot choose, so it reaches one goal whichever it was meant for."""
    from psdm.experiments.methods import build_navigator, methods_for

    demos = [arena.record(r, noise=True, seed=s) for r in arena.route_names for s in range(6)]
    by_name = {m.name: m for m in methods_for()}
    dt = arena.config["robot"]["dt_secs"]
    told = build_navigator(by_name["predictive-h8-uniform-goal"], demos, seed=0, dt_secs=dt)
    blind = build_navigator(by_name["predictive-h8-uniform-belief"], demos, seed=0, dt_secs=dt)
    reached_blind = set()
    for g in arena.route_names:
        others = [o for o in arena.route_names if o != g]
        r = psdm.run_trial(arena, told, arena.start_pose(g), goal=g, other_goals=others, seed=7)
        assert r.success, (g, r.outcome, r.reached)
        b = psdm.run_trial(arena, blind, arena.start_pose(g), goal=g, other_goals=others, seed=7)
        reached_blind.add(b.reached)
    assert len(reached_blind) < 3


def test_model_file_keeps_the_destinations(tmp_path, demos):
    nav = fit(demos, "belief")
    path = tmp_path / "nav.psdm"
    nav.save(path)
    back = psdm.Navigator.load(path)
    assert back.destination == "belief" and back.destinations == nav.destinations
    assert back.noise_floor == nav.noise_floor
    P = demos[4].perception
    np.testing.assert_array_equal(back.predict(P), nav.predict(P))
    assert back.memory.input_dim == 16 + 3


def test_bad_destination_arguments(demos):
    mem = psdm.SelfOrganizingSDM(locations=32, input_dim=16, seed=0)
    with pytest.raises(psdm.ParameterError, match="'belief', 'goal', 'graph' or 'recognise'"):
        psdm.Navigator.fit(mem, demos, destination="home")
    with pytest.raises(psdm.ParameterError, match="destination_radius_m"):
        psdm.Navigator.fit(mem, demos, destination_radius_m=2.0)
    pairs = [(d.perception, d.motor) for d in demos]
    with pytest.raises(psdm.ParameterError, match="no final position"):
        psdm.Navigator.fit(mem, pairs, destination="belief")
    with pytest.raises(psdm.ParameterError, match="destination_radius_m"):
        psdm.Navigator.fit(mem, demos, destination="belief", destination_radius_m=-1.0)


def run(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "psdm_cli", *map(str, args)], capture_output=True, text=True, check=False
    )


def test_cli_train_and_navigate_told_the_goal(tmp_path):
    model = tmp_path / "m.psdm"
    fast = ["--locations", "300", "--demos-per-route", "2"]
    r = run("train", BRANCHING, "-o", model, "--memory", "self-organizing", "--destination", "goal", "--quiet", *fast)
    assert r.returncode == 0, r.stderr
    nav = psdm.Navigator.load(model)
    assert nav.destination == "goal"
    assert [name for name, _ in nav.destinations] == ["A", "B", "C"]
    start = ",".join(str(v) for v in psdm.Arena.load(BRANCHING).start_pose("C"))
    out = tmp_path / "run.json"
    r = run("navigate", model, BRANCHING, "--start", start, "--goal", "C", "-o", out, "--quiet")
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert doc["metrics"]["goal"] == "C"
    r = run("train", BRANCHING, "-o", tmp_path / "x.psdm", "--destination", "somewhere", *fast)
    assert r.returncode == 2 and "--destination" in r.stderr
    assert not (tmp_path / "x.psdm").exists()


def test_predict_many_is_predict_per_sequence(arena, demos):
    nav = fit(demos, "goal")
    seqs = [d.perception for d in demos[:4]]
    goals = [(*d.pose[-1, :2], 1e-3) for d in demos[:4]]
    many = nav.predict_many(seqs, goals=goals)
    for out, p, g in zip(many, seqs, goals, strict=True):
        np.testing.assert_array_equal(out, nav.predict(p, goal=g))
    with pytest.raises(psdm.ParameterError, match="one goal per sequence"):
        nav.predict_many(seqs, goals=goals[:2])
    with pytest.raises(psdm.ParameterError, match="told the goal"):
        nav.predict_many(seqs)


@pytest.mark.parametrize("suite", ["branching", "one-one"])
def test_cli_eval_new_suites(tmp_path, suite):
    import jsonschema

    out = tmp_path / "res"
    methods = "self-organizing,predictive-h8-uniform-belief,predictive-h8-uniform-goal"
    fast = ["--trials", "2", "--demos-per-route", "2", "--locations", "200", "--methods", methods]
    r = run("eval", "--suite", suite, "-o", out, "-q", *fast)
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "results.json").read_text())
    schema = psdm.results_schema()
    jsonschema.validate(doc, schema)
    s = doc["suites"][0]
    assert s["suite"] == suite and s["case"] == {"branching": "one-many", "one-one": "one-one"}[suite]
    assert [m["told_goal"] for m in s["methods"]] == [False, False, True]
    kept = [t for t in s["trajectories"] if t["method"].endswith("-belief")]
    assert kept and all(len(t["beliefs"]) == len(t["poses"]) - 1 for t in kept)
    assert (out / f"{suite}-predictive-h8-uniform-belief-belief.svg").exists()
    # Told the goal, the belief is the goal throughout: no belief figure.
    assert not (out / f"{suite}-predictive-h8-uniform-goal-belief.svg").exists()
    assert "predictive-h8-uniform-goal-belief.svg" not in " ".join(doc["figures"])
    if suite == "one-one":
        assert {pr["route"] for pr in s["per_route"]} == {"south_west"}
    else:
        assert "(told the goal)" in (out / "summary.md").read_text()


def test_recognise_votes_for_three_seconds_then_holds_the_winner(tmp_path, demos):
    """The recognise-then-hold baseline: for the first 30 steps the belief (as the
    belief navigator's), while the destination with the training perception nearest
    each step's perception gets a vote (a numpy transcription here); from then on
    the winner alone, as if told."""
    arena = psdm.Arena.load(SMALL)
    recorded = [arena.record(r, noise=True, seed=s) for r in arena.route_names for s in (1, 2)]
    nav = fit(recorded, "recognise")
    believing = fit(recorded, "belief")
    assert nav.destination == "recognise"
    route = arena.route_names[-1]
    res = psdm.run_trial(arena, nav, arena.start_pose(route), seed=3, max_steps=80)
    same = psdm.run_trial(arena, believing, arena.start_pose(route), seed=3, max_steps=80)
    # Until the vote ends the navigator is the belief navigator, step for step.
    np.testing.assert_array_equal(res.beliefs[:29], same.beliefs[:29])
    np.testing.assert_array_equal(res.motors[:29], same.motors[:29])
    scale = lambda p: (p - nav.perception_center) / nav.perception_scale  # noqa: E731
    centers = np.array([c for _, c in nav.destinations])
    group = [int(np.argmin(np.hypot(*(centers - d.pose[-1, :2]).T))) for d in recorded]
    index = [
        np.concatenate([scale(d.perception) for d, g in zip(recorded, group, strict=True) if g == h])
        for h in range(len(centers))
    ]
    votes = np.zeros(len(centers), dtype=int)
    for p in scale(res.perceptions[:30]):
        votes[int(np.argmin([((ix - p) ** 2).sum(1).min() for ix in index]))] += 1
    held = int(np.argmax(votes))
    assert votes.sum() == 30
    # From step 30 on the belief is the held destination alone.
    assert (res.beliefs[29:, held] == 1.0).all()
    nav.save(tmp_path / "r.psdm")
    back = psdm.Navigator.load(tmp_path / "r.psdm")
    assert back.destination == "recognise"
    again = psdm.run_trial(arena, back, arena.start_pose(route), seed=3, max_steps=80)
    np.testing.assert_array_equal(again.poses, res.poses)


def test_the_memory_a_destination_navigator_fits_reads_its_new_width(demos):
    """Navigator.fit fits the memory in place with one more input per destination:
    its sizes, read before the fit, are read again after it."""
    mem = psdm.PredictiveSDM(locations=200, history=8)
    assert mem.input_dim == 16
    nav = psdm.Navigator.fit(mem, demos, destination="belief")
    assert mem.input_dim == 16 + len(nav.destinations) == mem.addresses.shape[1]
    assert nav.memory.input_dim == mem.input_dim and mem.locations == 200
