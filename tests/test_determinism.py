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
