"""Bad input gets one specific exception whose message names the argument."""

from __future__ import annotations

import numpy as np
import pytest

import psdm


@pytest.fixture
def mem():
    rng = np.random.default_rng(0)
    return psdm.PredictiveSDM(locations=16, input_dim=4, output_dim=2, history=2).fit(
        rng.normal(size=(30, 4)), rng.normal(size=(30, 2))
    )


def test_tree():
    for exc in (
        psdm.DimensionError,
        psdm.ParameterError,
        psdm.NonFiniteError,
        psdm.EmptyInputError,
        psdm.ModelFileError,
    ):
        assert issubclass(exc, psdm.PsdmError) and issubclass(exc, ValueError)


def test_wrong_dimensions(mem):
    with pytest.raises(psdm.DimensionError, match=r"p: expected shape \(4,\), got shape \(5,\)"):
        mem.act(np.zeros(5))
    with pytest.raises(psdm.DimensionError, match=r"perceptions: expected shape \(T, 4\)"):
        mem.predict(np.zeros((3, 5)))
    with pytest.raises(psdm.DimensionError, match=r"demonstration 1: motors: expected"):
        mem.fit([(np.zeros((3, 4)), np.zeros((3, 2))), (np.zeros((3, 4)), np.zeros((3, 3)))])
    with pytest.raises(psdm.DimensionError, match=r"demonstration 0: motors: expected shape"):
        mem.fit(np.zeros((3, 4)), np.zeros((4, 2)))
    with pytest.raises(psdm.DimensionError, match="gamma: expected 3 weights"):
        psdm.PredictiveSDM(history=2, gamma=[1.0, 1.0])


def test_non_finite_inputs(mem):
    P = np.zeros((5, 4))
    P[2, 1] = np.nan
    with pytest.raises(psdm.NonFiniteError, match="demonstration 0: perceptions: element 9 is NaN"):
        mem.fit(P, np.zeros((5, 2)))
    with pytest.raises(psdm.NonFiniteError, match="perception: element 0 is inf"):
        mem.act(np.array([np.inf, 0, 0, 0]))
    with pytest.raises(psdm.NonFiniteError, match="motor"):
        mem.partial_fit(np.zeros(4), np.array([0.0, -np.inf]))


def test_empty_demonstrations(mem):
    with pytest.raises(psdm.EmptyInputError, match="demonstration 0: no steps"):
        mem.fit(np.zeros((0, 4)), np.zeros((0, 2)))
    with pytest.raises(psdm.EmptyInputError, match="no demonstrations"):
        mem.fit([])
    with pytest.raises(psdm.ParameterError, match="motors: missing"):
        mem.fit(np.zeros((3, 4)))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"temperature_start": 0.0}, r"temperature_start = 0: expected a finite number > 0"),
        ({"temperature_end": -1.0}, r"temperature_end = -1: expected a finite number > 0"),
        ({"beta": 1.0}, r"beta = 1: expected a number in the open interval \(0, 1\)"),
        ({"beta": 0.0}, r"beta = 0: expected"),
        ({"initial_count": 0.0}, r"initial_count = 0"),
        ({"locations": 0}, r"locations = 0: expected an integer >= 1"),
        ({"schedule": "cosine"}, r"schedule = 'cosine': expected 'geometric' or 'linear'"),
        ({"init": "zeros"}, r"init = 'zeros': expected 'random' or 'samples'"),
        ({"gamma": "best"}, r"gamma = 'best'"),
        ({"gamma": [1.0, -1.0, 0.5]}, r"gamma = .*non-negative"),
    ],
)
def test_parameters_out_of_range(kwargs, message):
    with pytest.raises(psdm.ParameterError, match=message):
        psdm.PredictiveSDM(history=2, **kwargs)


def test_recall_temperature_checked(mem):
    with pytest.raises(psdm.ParameterError, match="temperature = 0"):
        mem.saliency(np.zeros(4), temperature=0.0)
    with pytest.raises(psdm.ParameterError, match="epochs = 0"):
        mem.fit(np.zeros((3, 4)), np.zeros((3, 2)), epochs=0)


def test_learned_gamma_needs_long_enough_demonstration():
    mem = psdm.PredictiveSDM(locations=4, input_dim=2, output_dim=1, history=5, gamma="learned")
    with pytest.raises(psdm.EmptyInputError, match="longer than history = 5"):
        mem.fit(np.ones((3, 2)), np.ones((3, 1)))


def test_kanerva_errors():
    with pytest.raises(psdm.ParameterError, match=r"radius = 65: expected an integer in \[0, address_bits = 64\]"):
        psdm.KanervaSDM(locations=10, address_bits=64, radius=65)
    k = psdm.KanervaSDM(locations=10, address_bits=8, data_bits=4, radius=3)
    with pytest.raises(psdm.DimensionError, match=r"address: expected shape \(8,\)"):
        k.read(np.zeros(7, dtype=np.uint8))
    with pytest.raises(psdm.ParameterError, match=r"address\[2\] = 2: expected a bit"):
        k.write(np.array([0, 1, 2, 0, 0, 0, 0, 0]), np.zeros(4, dtype=np.uint8))
    with pytest.raises(psdm.ParameterError, match="iterations"):
        k.read(np.zeros(8, dtype=np.uint8), iterations=3)


@pytest.mark.parametrize(
    "make",
    [
        lambda: psdm.SelfOrganizingSDM(locations=10**9),
        lambda: psdm.SelfOrganizingSDM(input_dim=10**12),
        lambda: psdm.PredictiveSDM(history=10**9),
        lambda: psdm.KanervaSDM(locations=10**12, address_bits=256, radius=100),
    ],
)
def test_memories_too_large_for_the_machine_are_errors_not_aborts(make):
    with pytest.raises(psdm.ParameterError, match="a size this machine can allocate"):
        make()
