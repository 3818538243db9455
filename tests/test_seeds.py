"""derive_seed: the one place seeds are derived, with the formulas results rest on."""

from __future__ import annotations

import pytest

import psdm
from psdm.experiments.seeds import PURPOSES, SEED_MAX, derive_seed


def test_the_formulas_are_the_ones_every_result_was_measured_with():
    for seed in (0, 1, 7, 12345, SEED_MAX):
        for i, k, a in [(0, 0, 0), (3, 11, 0), (2, 5, 4)]:
            assert derive_seed(seed, "recording", i, k, a) == seed * 10007 + 101 * i + k + 1_000_003 * a
        for j in (0, 1, 9):
            assert derive_seed(seed, "trials", j) == seed * 1_000_003 + 10_000 * j
        assert derive_seed(seed, "starts") == derive_seed(seed, "memory") == seed


def test_the_documented_bound_holds_at_the_largest_seed_and_indices():
    worst = max(
        derive_seed(SEED_MAX, "recording", 98, 100, 2**20 - 1),
        derive_seed(SEED_MAX, "trials", 99) + 9_999,
    )
    assert worst < 2**53


def test_within_the_documented_ranges_first_recordings_and_trials_never_collide():
    seeds = range(3)
    recs = [derive_seed(s, "recording", i, k, 0) for s in seeds for i in range(99) for k in range(101)]
    assert len(set(recs)) == len(recs)
    trials = [derive_seed(s, "trials", j) + t for s in seeds for j in range(100) for t in range(0, 10_000, 97)]
    assert len(set(trials)) == len(trials)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: derive_seed(0, "walks"), "purpose 'walks': expected one of " + ", ".join(PURPOSES)),
        (lambda: derive_seed(0, "trials"), "purpose 'trials' takes 1 indices, got 0"),
        (lambda: derive_seed(SEED_MAX + 1, "starts"), f"seed {SEED_MAX + 1}: expected an integer from 0 to {SEED_MAX}"),
        (lambda: derive_seed(-1, "memory"), "seed -1"),
        (lambda: derive_seed(0, "trials", -1), "must be >= 0"),
    ],
)
def test_bad_arguments_are_one_parameter_error(call, message):
    with pytest.raises(psdm.ParameterError, match=message.replace("(", r"\(").replace(")", r"\)")):
        call()
