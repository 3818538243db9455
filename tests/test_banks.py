"""The predictive memory's banks learn what they predict (docs/memories.md,
"Initialisation"): bank i of a sampled location starts at the motor i steps after
the sampled pair, checked against the demonstrations themselves; and on held-out
recordings of the sweep's X crossing each bank i >= 1 predicts the action it is for
(m_t) better than bank 0 does from the same perception (the delay line the banks
were when every bank started from m_tau), and is closer to m_t than to m_{t-i}."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

import psdm
from psdm.experiments.banks import bank_rows
from psdm.experiments.forks import fork_toml
from psdm.experiments.methods import Method, build_navigator
from psdm.experiments.protocol import PROTOCOL
from psdm.experiments.training import record_demos


def test_bank_i_starts_at_the_motor_i_steps_later():
    rng = np.random.default_rng(3)
    demos = [(rng.random((t, 5)), rng.normal(size=(t, 2))) for t in (40, 25)]
    history, m = 6, 50
    mem = psdm.PredictiveSDM(locations=m, input_dim=5, output_dim=2, history=history, seed=4)
    mem.initialize(demos)
    banks, w = mem.banks, mem.addresses
    for j in range(m):
        # The sampled pair: the training perception the address copies, exactly.
        ((d, tau),) = [(d, t) for d, (p, _) in enumerate(demos) for t in range(len(p)) if np.array_equal(p[t], w[j])]
        motors = demos[d][1]
        for i in range(history + 1):
            np.testing.assert_array_equal(banks[i, j], motors[min(tau + i, len(motors) - 1)])


def test_on_held_out_recordings_each_bank_predicts_the_action_it_is_for():
    arena = psdm.Arena.from_toml(fork_toml(0.0), "fork-0m")
    demos, _ = record_demos(arena, 0, PROTOCOL)
    held_out, _ = record_demos(arena, 7919, replace(PROTOCOL, demos_per_route=3))
    nav = build_navigator(
        Method("p", "predictive", 4, "uniform"), demos, seed=0, dt_secs=arena.config["robot"]["dt_secs"]
    )
    rows = bank_rows(nav, held_out)
    assert len(rows) == 5 and rows[0]["corr_now"] == rows[0]["corr_then"]
    for r in rows[1:]:
        assert r["corr_now"] > r["corr_delay"] and r["rms_now"] < r["rms_delay"], r
        assert r["corr_now"] > r["corr_then"] and r["rms_now"] < r["rms_then"], r
