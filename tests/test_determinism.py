"""Same seed, same bits, whatever the thread count."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    """
    import hashlib, numpy as np, psdm
    rng = np.random.default_rng(0)
    P = np.cumsum(rng.normal(size=(300, 16)), axis=0)
    M = np.tanh(P[:, :2])
    h = hashlib.sha256()
    mem = psdm.PredictiveSDM(locations=16384, input_dim=16, output_dim=2, history=4,
                             seed=7, gamma="learned")
    mem.fit([(P[:150], M[:150]), (P[150:], M[150:])], epochs=2)
    for a in (mem.addresses, mem.counts, mem.banks, mem.gamma, mem.predict(P)):
        h.update(np.ascontiguousarray(a).tobytes())
    k = psdm.KanervaSDM(locations=100_000, address_bits=256, radius=110, seed=1)
    A = rng.integers(0, 2, (10, 256))
    k.write_many(A, A)
    h.update(k.counters.tobytes()); h.update(k.read_many(A).tobytes())
    print(h.hexdigest())
    """
)


def _digest(threads: int) -> str:
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_bit_identical_across_thread_counts():
    one = _digest(1)
    assert len(one) == 64
    assert _digest(2) == one
    assert _digest(1) == one  # and run to run


SIMD_SCRIPT = textwrap.dedent(
    """
    import hashlib, numpy as np, psdm
    rng = np.random.default_rng(1)
    P = np.cumsum(rng.normal(size=(400, 16)), axis=0)
    M = np.tanh(P[:, :2])
    h = hashlib.sha256()
    # m = 300 stays on the serial loops (m n < 2^17) and leaves remainders.
    mem = psdm.PredictiveSDM(locations=300, input_dim=16, output_dim=2, history=8, seed=3,
                             temperature_start=5.0, temperature_end=0.05)
    mem.fit([(P[:200], M[:200]), (P[200:], M[200:])], epochs=2)
    for a in (mem.addresses, mem.counts, mem.banks, mem.predict(P), mem.saliency(P[7], temperature=1e-3)):
        h.update(np.ascontiguousarray(a).tobytes())
    print(psdm.simd_level(), h.hexdigest())
    """
)


def test_bit_identical_across_simd_levels():
    """The serial SDM loops are compiled per CPU level; forcing each one the CPU
    supports (in a child process, as the choice is made once) gives the same bits."""
    seen = {}
    for name in ("portable", "avx2", "avx512"):
        env = dict(os.environ, PSDM_SIMD=name)
        out = subprocess.run([sys.executable, "-c", SIMD_SCRIPT], env=env, capture_output=True, text=True, check=True)
        used, digest = out.stdout.split()
        assert used in ("portable", "avx2", "avx512")
        seen[used] = digest
    assert "portable" in seen
    assert len(set(seen.values())) == 1, seen
