"""The Suite registry: one object per suite, and everything that dispatches on a
suite's name goes through it."""

from __future__ import annotations

import json

import pytest

import psdm
from psdm.experiments.methods import methods_for
from psdm.experiments.protocol import PROTOCOL
from psdm.experiments.suites import SUITES, aliasing_start_sets, builtin_arena, check_suite, get_suite, suite_size


def test_the_registry_is_the_schema_and_the_seed_cases():
    schema = psdm.results_schema()
    text = json.dumps(schema)
    enum = ["homing", "aliasing", "sweep", "branching", "one-one"]
    assert list(SUITES) == enum and json.dumps(enum) in text
    assert {s.name: s.case for s in SUITES.values()} == {
        "homing": "many-one",
        "aliasing": "many-many",
        "sweep": "many-many",
        "branching": "one-many",
        "one-one": "one-one",
    }


def test_each_suite_knows_its_example_arena_or_that_it_takes_none():
    for s in SUITES.values():
        if s.takes_arena:
            assert builtin_arena(s.name).is_file()
        else:
            with pytest.raises(psdm.ParameterError, match="generates its own arenas"):
                builtin_arena(s.name)
    assert builtin_arena("one-one") == builtin_arena("homing")


def test_an_unknown_suite_is_one_error_naming_the_choices():
    with pytest.raises(psdm.ParameterError, match="suite 'walk': expected one of homing, aliasing, sweep"):
        get_suite("walk")
    with pytest.raises(psdm.ParameterError, match="suite 'walk'"):
        check_suite("walk", None)


def test_a_suite_checks_what_it_needs_of_an_arena(tmp_path):
    one_route = tmp_path / "one.toml"
    one_route.write_text(
        'name = "one"\n[arena]\nsize = [6.0, 6.0]\n[light]\nposition = [3.0, 3.0]\n'
        '[[routes]]\nname = "A"\nwaypoints = [[1.0, 1.0], [5.0, 1.0]]\n'
    )
    with pytest.raises(psdm.ParameterError, match=r"one.toml: the aliasing suite needs at least two routes"):
        check_suite("aliasing", one_route)
    with pytest.raises(psdm.ParameterError, match=r"one.toml: the homing suite needs a \[home\]"):
        check_suite("homing", one_route)
    check_suite("one-one", one_route)  # one route is enough to follow
    check_suite("sweep", one_route)  # the sweep ignores the arena


def test_sizes_count_the_trials_each_suite_runs():
    m = len(methods_for(PROTOCOL))
    assert suite_size("homing", None, 3) == m * 2 * 3
    assert suite_size("one-one", None, 4) == m * 4
    assert suite_size("sweep", None, 2) == m * 2 * 2 * len(PROTOCOL.sweep_lengths_m)
    routes = len(psdm.example_arena("aliasing").route_names)
    told = sum(x.told_goal for x in methods_for(PROTOCOL))
    assert suite_size("aliasing", None, 5) == routes * (m * 5 + told * 2 * 5)


def test_the_aliasing_start_sets_keep_their_route_starts_and_their_distances():
    """Told or not, the route starts are the same draws; the told sets' starts (a
    kidnapped trial's: where it is carried to) keep the protocol's distance from
    the goal they are told, and every kidnapping falls inside the route's run."""
    arena = psdm.Arena.load(builtin_arena("aliasing"))
    plain = aliasing_start_sets(arena, n=5, seed=3, p=PROTOCOL)
    told = aliasing_start_sets(arena, n=5, seed=3, p=PROTOCOL, told=True)
    assert [s.name for s in plain] == ["route-starts"] * 4
    assert [s.name for s in told] == ["route-starts"] * 4 + ["anywhere"] * 4 + ["kidnapped"] * 4
    for a, b in zip(plain, told[:4], strict=True):
        assert (a.route, a.goal, a.others) == (b.route, b.goal, b.others) and (a.poses == b.poses).all()
    for s in told[4:]:
        assert s.told_only and s.goal == s.route and s.route not in s.others
        where = s.poses if s.kidnaps is None else s.kidnaps[:, 1:]
        assert len(where) == PROTOCOL.told_trials_per_route
        gx, gy, _ = arena.goal_region(s.goal)
        assert (((where[:, 0] - gx) ** 2 + (where[:, 1] - gy) ** 2) ** 0.5 >= PROTOCOL.min_home_distance_m).all()
        if s.kidnaps is not None:
            steps = len(arena.record(s.route, noise=False))
            assert ((s.kidnaps[:, 0] >= 1) & (s.kidnaps[:, 0] <= steps)).all()
