"""The evaluation protocol's memory size rule and method selection."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

import psdm
from psdm.experiments import PROTOCOL, build_navigator
from psdm.experiments.methods import Method, locations_for, methods_for
from psdm_cli.flags import eval_protocol

SMALL = Path(__file__).resolve().parent / "data" / "small.toml"


@pytest.fixture(scope="module")
def demos() -> list[psdm.Demonstration]:
    arena = psdm.Arena.load(SMALL)
    return [arena.record(r, noise=True, seed=k) for k, r in enumerate(arena.route_names)]


def test_one_location_per_training_pair_by_default(demos):
    pairs = sum(len(d) for d in demos)
    assert PROTOCOL.locations is None
    assert locations_for(demos, None) == pairs
    assert locations_for(demos, 64) == 64
    for method in (Method("so", "self-organizing"), Method("p", "predictive", 2, "learned", context_secs=1.0)):
        nav = build_navigator(method, demos, seed=0, dt_secs=0.25)
        assert nav.memory.locations == pairs
    nav = build_navigator(
        Method("so", "self-organizing"), demos, seed=0, dt_secs=0.25, protocol=replace(PROTOCOL, locations=32)
    )
    assert nav.memory.locations == 32


def test_method_selection():
    chosen = methods_for(replace(PROTOCOL, methods=("self-organizing-ctx", "nearest-neighbour")))
    assert [m.name for m in chosen] == ["nearest-neighbour", "self-organizing-ctx"]  # the suites' order
    with pytest.raises(psdm.ParameterError, match="method 'lstm'"):
        methods_for(replace(PROTOCOL, methods=("lstm",)))


def test_eval_overrides_name_the_option():
    protocol, text = eval_protocol(methods="self-organizing", demos_per_route=3, locations=None, epochs=2)
    assert (protocol.methods, protocol.demos_per_route, protocol.locations, protocol.epochs) == (
        ("self-organizing",),
        3,
        None,
        2,
    )
    assert text == " --demos-per-route 3 --epochs 2 --methods self-organizing"
    with pytest.raises(psdm.ParameterError, match="--epochs 0"):
        eval_protocol(methods=None, demos_per_route=None, locations=None, epochs=0)
