"""Same seed, same bits, whatever the thread count."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import psdm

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


def test_threads_block_sets_the_pool_and_restores_it():
    from psdm.parallel import get_threads, max_threads, threads_in_use

    assert get_threads() is None
    with psdm.threads(1):
        assert get_threads() == 1 and threads_in_use() == 1
        with psdm.threads(3):
            assert threads_in_use() == 3
        assert threads_in_use() == 1
    assert get_threads() is None
    for bad in (0, max_threads() + 1):
        with pytest.raises(psdm.ParameterError, match="threads"), psdm.threads(bad):
            pass
    assert get_threads() is None


def test_threads_block_is_per_python_thread():
    import threading

    from psdm.parallel import threads_in_use

    seen: list[int] = []
    with psdm.threads(3):
        t = threading.Thread(target=lambda: seen.append(threads_in_use()))
        t.start()
        t.join()
        assert threads_in_use() == 3
    assert seen == [threads_in_use()]  # the other thread kept the global pool


def test_same_bits_in_one_and_three_thread_blocks():
    rng = np.random.default_rng(2)
    P = np.cumsum(rng.normal(size=(200, 16)), axis=0)
    M = np.tanh(P[:, :2])
    out = []
    for n in (1, 3):
        with psdm.threads(n):
            mem = psdm.PredictiveSDM(locations=8192, history=3, seed=5)
            mem.fit(P, M, epochs=1)
            out.append((mem.addresses.tobytes(), mem.banks.tobytes(), mem.predict(P).tobytes()))
    assert out[0] == out[1]


def test_map_threads_keeps_the_order_and_one_thread_per_item():
    from psdm.parallel import map_threads, threads_in_use

    with psdm.threads(2):
        seen = map_threads(lambda x: (x, threads_in_use()), list(range(7)))
    assert seen == [(x, 1) for x in range(7)]  # two items at a time, each on its own thread
    with psdm.threads(1):
        assert map_threads(lambda x: threads_in_use(), [0, 1]) == [1, 1]

    def boom(x: int) -> int:
        if x == 3:
            raise ValueError("item 3")
        return x

    with pytest.raises(ValueError, match="item 3"):
        map_threads(boom, list(range(6)))


def test_training_side_by_side_gives_the_bits_of_training_alone():
    rng = np.random.default_rng(4)
    P = np.cumsum(rng.normal(size=(300, 16)), axis=0)
    M = np.tanh(P[:, :2])

    def fit(h: int) -> bytes:
        nav = psdm.Navigator.fit(psdm.PredictiveSDM(locations=300, history=h, seed=h), [(P, M)])
        return nav.memory.banks.tobytes() + nav.predict(P).tobytes()

    from psdm.parallel import map_threads

    alone = [fit(h) for h in (1, 2, 3, 4)]
    with psdm.threads(2):
        assert map_threads(fit, [1, 2, 3, 4]) == alone


INDEX_SCRIPT = textwrap.dedent(
    """
    import hashlib, numpy as np, psdm
    rng = np.random.default_rng(3)
    P = np.cumsum(rng.normal(scale=0.2, size=(2500, 16)), axis=0)
    M = np.tanh(P[:, :2])
    mem = psdm.PredictiveSDM(locations=2048, history=4, seed=1, gamma="learned")  # 2048: recall uses the index
    mem.fit(P, M)
    nav = psdm.Navigator.fit(psdm.SelfOrganizingSDM(locations=1500, seed=2), [(P[:1500], M[:1500])])
    table = psdm.NearestNeighbour().fit(np.round(P, 1), M)  # 2,500 pairs, rounded: ties to break
    h = hashlib.sha256()
    for a in (mem.gamma, mem.predict(P), mem.predict(P, temperature=0.01), nav.predict(P), table.predict(P)):
        h.update(np.ascontiguousarray(a).tobytes())
    print(h.hexdigest())
    """
)


def test_recall_through_the_index_gives_the_full_scans_bits():
    """PSDM_INDEX=off forces the full scan; the index must not change a bit."""
    out = []
    for index in ("on", "off"):
        env = dict(os.environ, PSDM_INDEX=index)
        r = subprocess.run([sys.executable, "-c", INDEX_SCRIPT], env=env, capture_output=True, text=True, check=True)
        out.append(r.stdout.strip())
    assert len(out[0]) == 64 and out[0] == out[1]


def test_a_negative_thread_count_is_a_parameter_error():
    with pytest.raises(psdm.ParameterError, match="threads = -1"), psdm.threads(-1):
        pass
