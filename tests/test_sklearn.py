"""psdm.sklearn: the regressors against the memories they wrap, scikit-learn's own
estimator checks, pickling, cross-validation beside KNeighborsRegressor."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import psdm

from conftest import extra, random_demo

extra("sklearn")
from sklearn.model_selection import cross_val_score  # noqa: E402
from sklearn.neighbors import KNeighborsRegressor  # noqa: E402
from sklearn.utils.estimator_checks import check_estimator  # noqa: E402

from psdm.sklearn import PredictiveRegressor, SelfOrganizingRegressor  # noqa: E402

# The checks that cannot hold for a memory whose prediction for a row depends on
# the rows before it (equation 6): the order and the subset of rows matter.
PREDICTIVE_NOT_APPLICABLE = {
    "check_methods_sample_order_invariance": "row t's prediction fuses rows t-H..t: the order of rows is its input",
    "check_methods_subset_invariance": "a subset has other histories, so other predictions",
}


def _standardised(P):
    sd = P.std(0)
    return (P - P.mean(0)) / np.where(sd > 0, sd, 1.0)


def test_self_organizing_regressor_is_the_memory_on_standardised_rows(rng):
    P, M = random_demo(rng, 300, 5, 2)
    reg = SelfOrganizingRegressor(random_state=7).fit(P, M)
    seed = np.random.RandomState(7).randint(0, 2**31 - 1)
    mem = psdm.SelfOrganizingSDM(locations=300, input_dim=5, output_dim=2, seed=int(seed), init="samples")
    mem.fit(_standardised(P), M)
    Q = P[::7] + 0.05
    Qs = (Q - P.mean(0)) / P.std(0)
    np.testing.assert_array_equal(reg.predict(Q), mem.predict(Qs))
    np.testing.assert_array_equal(reg.memory_.addresses, mem.addresses)
    # One target: a 1-D y gives a 1-D prediction of the same values.
    one = SelfOrganizingRegressor(random_state=7).fit(P, M[:, 0])
    assert one.predict(Q).shape == (len(Q),)


def test_predictive_regressor_trains_on_the_sequences_lengths_gives(rng):
    P1, M1 = random_demo(rng, 120, 4, 2)
    P2, M2 = random_demo(rng, 80, 4, 2)
    X, Y = np.concatenate([P1, P2]), np.concatenate([M1, M2])
    reg = PredictiveRegressor(history=3, random_state=1).fit(X, Y, lengths=[120, 80])
    seed = int(np.random.RandomState(1).randint(0, 2**31 - 1))
    Xs = _standardised(X)
    mem = psdm.PredictiveSDM(locations=200, input_dim=4, output_dim=2, history=3, seed=seed, init="samples")
    mem.fit([(Xs[:120], M1), (Xs[120:], M2)])
    np.testing.assert_array_equal(
        reg.predict(X, lengths=[120, 80]), np.concatenate([mem.predict(Xs[:120]), mem.predict(Xs[120:])])
    )
    # One sequence is another training: histories then run across the boundary.
    assert not np.array_equal(PredictiveRegressor(history=3, random_state=1).fit(X, Y).memory_.banks, mem.banks)
    for bad, what in (([120, 79], "add up to 199"), ([200, 0], "positive"), ([1.5, 198.5], "positive")):
        with pytest.raises(ValueError, match=what):
            reg.fit(X, Y, lengths=bad)


# Checks scikit-learn itself skips here: the array API check needs SCIPY_ARRAY_API=1
# and array_api_strict; the pandas check needs pandas (predictive-sdm[sklearn] does not bring it).
SKIPPED_BY_SKLEARN = {"check_array_api_input", "check_regressor_data_not_an_array"}


@pytest.mark.parametrize(
    "estimator, not_applicable",
    [(SelfOrganizingRegressor(), {}), (PredictiveRegressor(history=2), PREDICTIVE_NOT_APPLICABLE)],
    ids=["self-organizing", "predictive"],
)
def test_scikit_learns_estimator_checks_pass(estimator, not_applicable):
    results = check_estimator(estimator, expected_failed_checks=not_applicable, on_fail=None, on_skip=None)
    status = {r["check_name"]: r["status"] for r in results}
    assert len(status) > 40
    failed = {name: s for name, s in status.items() if s not in ("passed", "xfail")}
    assert set(failed) <= SKIPPED_BY_SKLEARN and set(failed.values()) <= {"skipped"}, failed
    assert {name for name, s in status.items() if s == "xfail"} == set(not_applicable)


def test_fitted_regressors_pickle_with_their_memory(rng):
    P, M = random_demo(rng, 150, 3, 2)
    for reg in (
        SelfOrganizingRegressor(random_state=0).fit(P, M),
        PredictiveRegressor(history=2, random_state=0).fit(P, M),
    ):
        back = pickle.loads(pickle.dumps(reg))
        np.testing.assert_array_equal(back.predict(P), reg.predict(P))
        assert back.get_params() == reg.get_params()


def test_partial_fit_learns_online_at_the_end_temperature(rng):
    P, M = random_demo(rng, 400, 3, 1)
    reg = SelfOrganizingRegressor(locations=64, random_state=0)
    for lo in range(0, 400, 100):
        reg.partial_fit(P[lo : lo + 100], M[lo : lo + 100, 0])
    assert reg.memory_.temperature == reg.temperature_end
    assert reg.memory_.steps_trained == 400
    assert reg.score(P, M[:, 0]) > 0.5
    with pytest.raises(ValueError, match="3 features"):
        reg.partial_fit(P[:, :2], M[:, 0])


def test_cross_validation_beside_k_nearest_neighbours(rng):
    P, M = random_demo(rng, 400, 4, 1)
    y = M[:, 0]
    so = cross_val_score(SelfOrganizingRegressor(random_state=0), P, y, cv=4)
    knn = cross_val_score(KNeighborsRegressor(n_neighbors=5), P, y, cv=4)
    assert so.shape == knn.shape == (4,)
    assert np.isfinite(so).all() and so.mean() > 0.5


def test_the_cross_validation_example_runs_and_the_memory_generalises(capsys):
    import runpy
    from pathlib import Path

    runpy.run_path(str(Path(__file__).parents[1] / "examples" / "sklearn_cross_validation.py"), run_name="__main__")
    lines = [line for line in capsys.readouterr().out.splitlines() if line.startswith(("psdm ", "sklearn "))]
    assert len(lines) == 4
    psdm_r2 = float(lines[0].split("R^2 ")[1].split()[0])
    assert psdm_r2 > 0.5, lines[0]
