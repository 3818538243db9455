"""Kanerva's SDM: activation statistics from the binomial tail, recall, saturation."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from math import comb

import numpy as np
import pytest

import psdm


def binomial_tail(n: int, radius: int) -> float:
    """P(Binomial(n, 1/2) <= radius): the chance a random location is activated."""
    return sum(comb(n, i) for i in range(radius + 1)) / 2**n


def test_binomial_tail_value():
    assert binomial_tail(256, 103) == pytest.approx(0.00106684, rel=1e-5)


def test_mean_activation_matches_binomial_tail():
    m, n, radius = 200_000, 256, 103
    mem = psdm.KanervaSDM(locations=m, address_bits=n, radius=radius, data_bits=8, seed=4)
    rng = np.random.default_rng(0)
    counts = np.array([len(mem.activated(rng.integers(0, 2, n))) for _ in range(300)])
    expected = m * binomial_tail(n, radius)
    se = counts.std(ddof=1) / np.sqrt(len(counts))
    assert abs(counts.mean() - expected) < 4 * se, (counts.mean(), expected, se)


def test_activated_is_exactly_the_radius_ball():
    mem = psdm.KanervaSDM(locations=3000, address_bits=70, radius=30, data_bits=4, seed=1)
    a = np.random.default_rng(1).integers(0, 2, 70)
    d = np.sum(mem.addresses != a, axis=1)  # Hamming distance, from the unpacked bits
    np.testing.assert_array_equal(mem.activated(a), np.flatnonzero(d <= 30))
    np.testing.assert_array_equal(mem.distances(a), d)


def test_word_written_once_reads_back_nearby():
    n = 256
    mem = psdm.KanervaSDM(locations=50_000, address_bits=n, radius=115, seed=2)
    rng = np.random.default_rng(5)
    a = rng.integers(0, 2, n).astype(np.uint8)
    word = rng.integers(0, 2, n).astype(np.uint8)
    assert mem.write(a, word) > 0
    np.testing.assert_array_equal(mem.read(a), word)
    for flips in (1, 3, 8):
        cue = a.copy()
        cue[rng.choice(n, flips, replace=False)] ^= 1
        np.testing.assert_array_equal(mem.read(cue), word)


def test_iterated_reading_converges_to_stored_word():
    n = 256
    mem = psdm.KanervaSDM(locations=20_000, address_bits=n, radius=111, seed=3)
    rng = np.random.default_rng(6)
    words = rng.integers(0, 2, (20, n)).astype(np.uint8)
    mem.write_many(words, words)  # autoassociative
    cue = words[7].copy()
    cue[rng.choice(n, 40, replace=False)] ^= 1
    once = mem.read(cue)
    final = mem.read(cue, iterations=10)
    assert np.sum(final != words[7]) <= np.sum(once != words[7])
    np.testing.assert_array_equal(final, words[7])
    np.testing.assert_array_equal(mem.read_many(words[:3], iterations=10), words[:3])


def test_write_many_equals_sequential_writes():
    rng = np.random.default_rng(8)
    A = rng.integers(0, 2, (30, 64)).astype(bool)
    D = rng.integers(0, 2, (30, 16)).astype(bool)
    a = psdm.KanervaSDM(locations=4000, address_bits=64, data_bits=16, radius=24, seed=0)
    b = psdm.KanervaSDM(locations=4000, address_bits=64, data_bits=16, radius=24, seed=0)
    counts = a.write_many(A, D)
    for i in range(30):
        assert b.write(A[i], D[i]) == counts[i]
    np.testing.assert_array_equal(a.counters, b.counters)
    np.testing.assert_array_equal(a.read_many(A), np.stack([b.read(x) for x in A]))
    # counters: +1 for a 1 bit, -1 for a 0 bit, summed over the writes that hit them
    expected = np.zeros((4000, 16), dtype=np.int64)
    for i in range(30):
        expected[a.activated(A[i])] += np.where(D[i], 1, -1)
    np.testing.assert_array_equal(a.counters, expected)


def test_small_address_spaces_have_unique_addresses():
    mem = psdm.KanervaSDM(locations=1024, address_bits=10, radius=3)
    assert len({tuple(r) for r in mem.addresses}) == 1024
    with pytest.raises(psdm.ParameterError, match="locations = 1025"):
        psdm.KanervaSDM(locations=1025, address_bits=10, radius=3)


def test_every_hamming_kernel_activates_the_same_locations():
    """The scan's kernel is chosen per CPU; forcing each one the CPU supports (in a
    child process, since the choice is made once) gives the same activations."""
    code = (
        "import numpy as np, psdm\n"
        "k = psdm.KanervaSDM(locations=20000, address_bits=300, radius=135, seed=3)\n"
        "q = np.random.default_rng(1).integers(0, 2, (4, 300), dtype=np.uint8)\n"
        "print(psdm.KanervaSDM.kernel(), [k.activated(r).tolist() for r in q])\n"
    )
    seen = {}
    for name in ("portable", "avx2", "avx512"):
        env = dict(os.environ, PSDM_HAMMING=name)
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        used, hits = out.stdout.split(" ", 1)
        assert used in ("portable", "avx2", "avx512")
        seen[used] = hits
    assert "portable" in seen
    assert len(set(seen.values())) == 1, seen.keys()
    assert len(ast.literal_eval(next(iter(seen.values())))[0]) > 0


def test_a_memory_that_holds_nothing_refuses_to_read(tmp_path):
    """Like every memory that was never trained: one clear error, not a word of zeros."""
    mem = psdm.KanervaSDM(address_bits=64, data_bits=8, locations=200, radius=26, seed=0)
    a = np.random.default_rng(0).integers(0, 2, 64, dtype=np.uint8)
    for read in (lambda: mem.read(a), lambda: mem.read_many(a[None, :])):
        with pytest.raises(psdm.EmptyInputError, match="holds nothing: write to it first"):
            read()
    mem.save(tmp_path / "empty.psdm")
    with pytest.raises(psdm.EmptyInputError):
        psdm.load(tmp_path / "empty.psdm").read(a)
    assert mem.read_many(np.zeros((0, 64), dtype=np.uint8)).shape == (0, 8)  # nothing asked, nothing read
    mem.write(a, np.ones(8, dtype=np.uint8))
    np.testing.assert_array_equal(mem.read(a), np.ones(8))
    mem.save(tmp_path / "one.psdm")
    np.testing.assert_array_equal(psdm.load(tmp_path / "one.psdm").read(a), np.ones(8))
