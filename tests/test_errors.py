"""Bad input gets one specific exception whose message names the argument."""

from __future__ import annotations

from pathlib import Path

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
        ({"init": "zeros"}, r"init = 'zeros': expected 'random', 'samples' or 'samples-current'"),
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


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: psdm.SelfOrganizingSDM(locations=-1), "locations = -1: expected an integer >= 0"),
        (lambda: psdm.PredictiveSDM(history=-2), "history = -2"),
        (lambda: psdm.PredictiveSDM(seed=-1), r"seed = -1: expected an integer in \[0, 2\^64\)"),
        (lambda: psdm.SelfOrganizingSDM(seed=2**64), "seed = 18446744073709551616"),
        (lambda: psdm.KanervaSDM(locations=10, address_bits=8, radius=-1), "radius = -1"),
        (lambda: psdm.NearestNeighbour(-3), "input_dim = -3"),
        (lambda: psdm.address_dim(-1), "context_lag = -1"),
        (
            lambda: psdm.SelfOrganizingSDM(locations=4, input_dim=2, output_dim=1).fit(
                np.zeros((3, 2)), np.zeros((3, 1)), epochs=-1
            ),
            "epochs = -1",
        ),
    ],
)
def test_negative_integers_are_parameter_errors(call, message):
    """Issue 13 item 5: not a bare OverflowError from the conversion."""
    with pytest.raises(psdm.ParameterError, match=message):
        call()


def test_negative_trial_arguments_are_parameter_errors():
    aliasing = psdm.Arena.load(Path(__file__).resolve().parents[1] / "examples" / "arenas" / "aliasing.toml")
    with pytest.raises(psdm.ParameterError, match="seed = -5"):
        aliasing.sense((1.0, 1.0, 0.0), seed=-5)
    with pytest.raises(psdm.ParameterError, match="max_steps = -1"):
        aliasing.record("A", max_steps=-1)
    teacher = psdm.Teacher(aliasing, "A")
    starts = np.array([aliasing.start_pose("A")] * 2)
    # Trial i gets seeds + i: the last one would pass 2^64.
    with pytest.raises(psdm.ParameterError, match="seeds"):
        psdm.run_trials(aliasing, teacher, starts, goal="A", seeds=2**64 - 1)
    with pytest.raises(psdm.ParameterError, match="seeds = -1"):
        psdm.run_trials(aliasing, teacher, starts, goal="A", seeds=[0, -1])


def test_motors_too_large_to_scale_are_refused():
    """Issue 13 item 8: 1e300 motors gave NaN actions (and 'metadata: not JSON')."""
    P = np.random.default_rng(0).normal(size=(6, 16))
    M = np.array([[1e300, 0.0], [-1e300, 0.0], [0.0, 0.0]] * 2)
    with pytest.raises(psdm.ParameterError, match="motors: column 0 has values too large to scale"):
        psdm.Navigator.fit(psdm.SelfOrganizingSDM(locations=4), [(P, M)])


def test_log_shape_errors_name_the_file(tmp_path):
    path = tmp_path / "bad.npz"
    np.savez(path, perception=np.zeros((5, 3)), motor=np.zeros((5, 2)), pose=np.zeros((5, 3)))
    with pytest.raises(psdm.LogError, match=r"bad\.npz: perception: expected shape \(T, 16\)"):
        psdm.load_log(path)


def test_write_errors_name_the_users_path(tmp_path):
    """Not the hidden temporary file beside it."""
    (tmp_path / "file").write_text("x")
    target = tmp_path / "file" / "model.psdm"
    with pytest.raises(NotADirectoryError) as e:
        psdm.atomic.write_atomic(target, b"data")
    assert e.value.filename == str(target)
    with pytest.raises(OSError, match="model.psdm"):
        psdm.SelfOrganizingSDM(locations=4).save(target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]
