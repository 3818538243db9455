"""The memories against the independent numpy transcription of equations 1-6."""

from __future__ import annotations

import numpy as np
import pytest

import psdm

from conftest import random_demo
from reference import ReferenceMemory, learned_gamma, saliency, schedule

CASES = [
    # m, n, k, history, t_start, t_end, schedule
    (8, 3, 1, 0, 2.0, 0.5, "geometric"),
    (32, 16, 2, 2, 4.0, 0.05, "geometric"),
    (64, 5, 3, 4, 1.0, 0.01, "linear"),
    (9000, 16, 2, 8, 10.0, 0.1, "geometric"),  # above the parallel threshold (m n >= 2^17)
    (20, 4, 2, 3, 1e-3, 1e-3, "geometric"),  # one fixed, cold temperature
]


def _reference_of(mem, gamma) -> ReferenceMemory:
    return ReferenceMemory(mem.addresses, mem.counts, mem.banks, mem.get_params()["beta"], gamma)


@pytest.mark.parametrize(("m", "n", "k", "history", "t0", "t1", "kind"), CASES)
def test_fit_matches_reference_step_by_step(rng, m, n, k, history, t0, t1, kind):
    demos = [random_demo(rng, 40, n, k), random_demo(rng, 25, n, k)]
    mem = psdm.PredictiveSDM(
        locations=m,
        input_dim=n,
        output_dim=k,
        history=history,
        seed=3,
        temperature_start=t0,
        temperature_end=t1,
        schedule=kind,
        beta=0.3,
        initial_count=1.5,
    )
    mem.initialize(demos)
    ref = _reference_of(mem, np.full(history + 1, 1.0))
    epochs = 2
    total = epochs * sum(len(P) for P, _ in demos)
    temps = schedule(t0, t1, total, kind)
    s = 0
    # Train the Rust memory one demonstration at a time to compare each step's state.
    for _ in range(epochs):
        for P, M in demos:
            ref.train_demo(P, M, temps[s : s + len(P)])
            s += len(P)
    mem.fit(demos, epochs=epochs, warm_start=True)
    np.testing.assert_allclose(mem.addresses, ref.W, rtol=0, atol=1e-9)
    np.testing.assert_allclose(mem.counts, ref.c, rtol=0, atol=1e-9)
    np.testing.assert_allclose(mem.banks, ref.B, rtol=0, atol=1e-9)
    assert mem.temperature == t1
    P, _ = demos[0]
    np.testing.assert_allclose(mem.predict(P), ref.predict(P, t1), rtol=0, atol=1e-9)
    for p in P[:5]:
        np.testing.assert_allclose(mem.saliency(p), saliency(ref.W, p, t1), rtol=0, atol=1e-9)


@pytest.mark.parametrize("temperature", [1e-12, 1e-3, 0.7, 50.0, 1e12])
def test_partial_fit_each_step_matches_reference(rng, temperature):
    n, k, m = 6, 2, 40
    P, M = random_demo(rng, 30, n, k)
    so = psdm.SelfOrganizingSDM(
        locations=m,
        input_dim=n,
        output_dim=k,
        temperature_start=temperature,
        temperature_end=temperature,
        beta=0.5,
    )
    ref = ReferenceMemory(so.addresses, so.counts, so.motors[None], 0.5, np.ones(1))
    for t in range(len(P)):
        so.partial_fit(P[t], M[t])
        ref.train_demo(P[t : t + 1], M[t : t + 1], np.array([temperature]))
        np.testing.assert_allclose(so.addresses, ref.W, rtol=0, atol=1e-9)
        np.testing.assert_allclose(so.counts, ref.c, rtol=0, atol=1e-9)
        np.testing.assert_allclose(so.motors, ref.B[0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(so.act(P[t]), ref.output(P[t], temperature), atol=1e-9)


def test_act_sequence_equals_predict_and_reference(rng):
    n, k, h = 5, 2, 3
    demo = random_demo(rng, 50, n, k)
    gamma = np.array([0.4, 0.3, 0.2, 0.1])
    mem = psdm.PredictiveSDM(locations=30, input_dim=n, output_dim=k, history=h, gamma=gamma)
    mem.fit([demo], epochs=3)
    ref = _reference_of(mem, gamma)
    P, _ = demo
    acts = np.stack([mem.act(p) for p in P])
    np.testing.assert_array_equal(acts, mem.predict(P))
    np.testing.assert_allclose(acts, ref.predict(P, mem.temperature), atol=1e-9)
    mem.reset()
    np.testing.assert_array_equal(mem.act(P[0]), acts[0])


def test_learned_gamma_matches_reference_nnls(rng):
    n, k, h = 4, 2, 4
    demos = [random_demo(rng, 60, n, k), random_demo(rng, 45, n, k)]
    mem = psdm.PredictiveSDM(locations=24, input_dim=n, output_dim=k, history=h, gamma="learned", seed=1)
    mem.fit(demos, epochs=2)
    assert mem.gamma_mode == "learned"
    assert mem.gamma.min() >= 0 and abs(mem.gamma.sum() - 1) < 1e-12
    ref = _reference_of(mem, mem.gamma)
    expected = learned_gamma(ref, demos, mem.temperature)
    np.testing.assert_allclose(mem.gamma, expected, atol=1e-6)


def test_history_zero_is_self_organizing(rng):
    demo = random_demo(rng, 80, 7, 2)
    kw = dict(locations=50, input_dim=7, output_dim=2, seed=9, init="random")
    a = psdm.SelfOrganizingSDM(**kw).fit([demo], epochs=2)
    b = psdm.PredictiveSDM(history=0, **kw).fit([demo], epochs=2)
    np.testing.assert_array_equal(a.addresses, b.addresses)
    np.testing.assert_array_equal(a.motors, b.banks[0])
    np.testing.assert_array_equal(a.predict(demo[0]), b.predict(demo[0]))


def test_more_locations_than_samples_copy_the_samples_again(rng):
    """Locations beyond the number of training pairs start on the data (location j
    copies location j - T), not at random in the data's box, where a random code
    dimension could win every recall."""
    P, M = random_demo(rng, 50, 4, 2)
    mem = psdm.PredictiveSDM(locations=120, input_dim=4, output_dim=2, history=2, init="samples")
    mem.initialize(P, M)
    rows = {tuple(r): i for i, r in enumerate(P)}
    picked = [rows[tuple(w)] for w in mem.addresses]  # every address is a sample
    assert len(set(picked[:50])) == 50 and picked[50:] == picked[:50] + picked[:20]
    np.testing.assert_array_equal(mem.banks[:, 50:100], mem.banks[:, :50])


def test_samples_init_copies_training_pairs(rng):
    P, M = random_demo(rng, 50, 4, 2)
    mem = psdm.PredictiveSDM(locations=20, input_dim=4, output_dim=2, history=2, init="samples")
    mem.initialize(P, M)
    rows = {tuple(r): i for i, r in enumerate(P)}
    picked = [rows[tuple(w)] for w in mem.addresses]  # every address is a sample
    assert len(set(picked)) == 20  # distinct samples while there are enough
    for i in range(3):  # bank i: the motor i steps after the sample, clamped at the end
        np.testing.assert_array_equal(mem.banks[i], M[np.minimum(np.array(picked) + i, len(M) - 1)])
    np.testing.assert_array_equal(mem.counts, np.ones(20))
    assert mem.temperature == mem.get_params()["temperature_start"]


def test_random_init_inside_data_range(rng):
    P, M = random_demo(rng, 50, 4, 2)
    mem = psdm.SelfOrganizingSDM(locations=500, input_dim=4, output_dim=2, init="random")
    mem.initialize(P, M)
    assert np.all(mem.addresses >= P.min(0)) and np.all(mem.addresses <= P.max(0))
    assert np.all(mem.motors >= M.min(0)) and np.all(mem.motors <= M.max(0))
    # Spread over the range, not clustered: each dimension's draws cover most of it.
    span = (mem.addresses.max(0) - mem.addresses.min(0)) / (P.max(0) - P.min(0))
    assert np.all(span > 0.95)
