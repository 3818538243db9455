"""Every seed a suite derives from its one seed, in one place.

A suite run on seed s records its demonstrations, builds its memories, draws its
start poses and runs its trials from seeds derived here; nothing else in psdm
does arithmetic on a seed. The formulas are fixed: changing one changes every
result, and the results' identity across releases rests on them.
"""

from __future__ import annotations

import psdm

#: The largest seed a suite takes (`psdm eval --seed`, `evaluate(seeds=...)`).
#: Its bound is what `derive_seed` documents: every derived seed of a seed up to
#: SEED_MAX, with indices in their ranges, stays below 2^53 (so it is exact as a
#: float too) and far below 2^64 (the simulator's seeds are u64).
SEED_MAX = 2**32 - 1

#: purpose -> (the seed's multiplier, each index's stride). A derived seed is
#: seed * multiplier + sum(index * stride).
PURPOSES: dict[str, tuple[int, tuple[int, ...]]] = {
    # A demonstration: route i of the arena, repeat k, attempt a (a recording that
    # misses its goal is driven again with the next attempt).
    "recording": (10_007, (101, 1, 1_000_003)),
    # The trials of start set j: trial t of the set gets this + t (the simulator
    # adds t).
    "trials": (1_000_003, (10_000,)),
    # The start poses of a suite (numpy's generator), and a method's memory
    # (its addresses and its fit): the seed itself.
    "starts": (1, ()),
    "memory": (1, ()),
}


def derive_seed(seed: int, purpose: str, *indices: int) -> int:
    """The seed for `purpose` (a key of `PURPOSES`) and its indices, from a suite's
    `seed` in [0, SEED_MAX]:

    - "recording", route i, repeat k, attempt a: seed * 10,007 + 101 i + k + 1,000,003 a.
      First attempts are distinct for every (seed, i, k) with i < 99 and k < 101
      (101 i + k < 10,007); a retry may share a seed with another seed's recording.
    - "trials", start set j: seed * 1,000,003 + 10,000 j; trial t of the set gets
      this + t. Distinct for every (seed, j, t) with j < 100 and t < 10,000.
    - "starts" and "memory": the seed itself.

    The bound: with seed <= SEED_MAX = 2^32 - 1 and indices in those ranges every
    result is below 2^53 (at most 4.3e15, for "trials"), exact in a float and far
    inside the simulator's u64. Raises psdm.ParameterError for an unknown purpose, a wrong
    number of indices, a negative index or a seed outside [0, SEED_MAX]."""
    if purpose not in PURPOSES:
        raise psdm.ParameterError(f"purpose {purpose!r}: expected one of {', '.join(PURPOSES)}")
    mult, strides = PURPOSES[purpose]
    if len(indices) != len(strides):
        raise psdm.ParameterError(f"purpose {purpose!r} takes {len(strides)} indices, got {len(indices)}")
    if not 0 <= seed <= SEED_MAX:
        raise psdm.ParameterError(f"seed {seed}: expected an integer from 0 to {SEED_MAX}")
    if any(x < 0 for x in indices):
        raise psdm.ParameterError(f"purpose {purpose!r}: indices {indices} must be >= 0")
    return seed * mult + sum(x * s for x, s in zip(indices, strides, strict=True))
