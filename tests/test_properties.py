"""Hypothesis properties of the memories: invariants that hold for any input."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import psdm

finite = st.floats(-50, 50, allow_nan=False, allow_infinity=False)
temperatures = st.floats(1e-12, 1e12, allow_nan=False, allow_infinity=False)


def _trained(seed: int, history: int, m: int = 12, n: int = 3, k: int = 2):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(40, n)) * 3
    M = rng.normal(size=(40, k))
    mem = psdm.PredictiveSDM(locations=m, input_dim=n, output_dim=k, history=history, seed=seed, init="random")
    return mem.fit(P, M), P


@settings(max_examples=60, deadline=None)
@given(p=arrays(np.float64, 3, elements=finite), t=temperatures, seed=st.integers(0, 5))
def test_saliency_is_a_probability_vector(p, t, seed):
    mem, _ = _trained(seed, 0)
    s = mem.saliency(p, temperature=t)
    assert np.all(np.isfinite(s)) and np.all(s >= 0)
    assert abs(s.sum() - 1.0) < 1e-12


@settings(max_examples=40, deadline=None)
@given(
    P=arrays(np.float64, (6, 3), elements=finite),
    t=temperatures,
    history=st.integers(0, 4),
    seed=st.integers(0, 5),
)
def test_outputs_in_convex_hull_of_motor_prototypes(P, t, history, seed):
    mem, _ = _trained(seed, history)
    out = mem.predict(P, temperature=t)
    banks = mem.banks.reshape(-1, 2)
    lo, hi = banks.min(0), banks.max(0)
    eps = 1e-9 * (1 + np.abs(banks).max())
    assert np.all(out >= lo - eps) and np.all(out <= hi + eps)
    # Each bank estimate is exactly the saliency-weighted prototype average (eq. 5).
    est = mem.bank_estimates(P[0], temperature=t)
    s = mem.saliency(P[0], temperature=t)
    np.testing.assert_allclose(est, np.einsum("j,hjk->hk", s, mem.banks), atol=eps)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 1000), T=st.integers(1, 30), epochs=st.integers(1, 3))
def test_history_zero_equals_self_organizing(seed, T, epochs):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(T, 4))
    M = rng.normal(size=(T, 2))
    kw = dict(locations=10, input_dim=4, output_dim=2, seed=seed)
    a = psdm.SelfOrganizingSDM(**kw).fit(P, M, epochs=epochs)
    b = psdm.PredictiveSDM(history=0, **kw).fit(P, M, epochs=epochs)
    np.testing.assert_array_equal(a.addresses, b.addresses)
    np.testing.assert_array_equal(a.counts, b.counts)
    np.testing.assert_array_equal(a.motors, b.banks[0])
    np.testing.assert_array_equal(a.predict(P), b.predict(P))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 1000))
def test_histories_do_not_cross_demonstrations(seed):
    """Training on [A, B] equals training on A, then warm-starting on B with the rest
    of the schedule: bank i > 0 never pairs B's motors with A's perceptions."""
    rng = np.random.default_rng(seed)
    A = (rng.normal(size=(12, 3)), rng.normal(size=(12, 2)))
    B = (rng.normal(size=(9, 3)), rng.normal(size=(9, 2)))
    kw = dict(locations=8, input_dim=3, output_dim=2, history=3, seed=seed)
    kw |= dict(temperature_start=0.5, temperature_end=0.5)
    both = psdm.PredictiveSDM(**kw).initialize([A, B]).fit([A, B], warm_start=True)
    split = psdm.PredictiveSDM(**kw).initialize([A, B]).fit([A], warm_start=True)
    split.fit([B], warm_start=True)
    np.testing.assert_allclose(split.banks, both.banks, rtol=0, atol=1e-12)
    np.testing.assert_allclose(split.addresses, both.addresses, rtol=0, atol=1e-12)
