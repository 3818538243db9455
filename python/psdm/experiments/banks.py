"""Open loop, per motor bank of a predictive navigator: how close bank i's estimate
of the current action (from the perception i steps back) is to the demonstrated
action m_t it exists to predict, and to m_{t-i}, the action at the perception it
was indexed with (a bank that copies bank 0 tracks the latter), and as the
baseline bank i replaces, bank 0's estimate from the same perception p_{t-i} (the
delay line of the Markov policy that banks initialised from m_tau amounted to).

Which of m_t and m_{t-i} an estimate from p_{t-i} is closer to is not a test of
prediction: where the action has a component that persists for some steps and
cannot be foreseen (the teacher's wander), even the best predictor of m_t from
p_{t-i} is closer to m_{t-i}. The test is that bank i predicts m_t better than
bank 0 at the same perception does.
scripts/bank_diagnostic.py prints the table of docs/results.md from it."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

import psdm


def rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)))


def corr(a: np.ndarray, b: np.ndarray) -> float:
    if np.std(a) == 0 or np.std(b) == 0:
        return float("nan")
    return float(np.corrcoef(a, b)[0, 1])


def bank_rows(nav: psdm.Navigator, held_out: Sequence[psdm.Demonstration]) -> list[dict[str, float]]:
    """Per bank i: correlation and RMS of its steering estimate with m_t and m_{t-i},
    and of bank 0's estimate from the same perception with m_t (`*_delay`),
    over every held-out step where the estimate exists (t >= i). Steering only:
    the speed barely varies along a route."""
    h = nav.memory.history + 1  # type: ignore[union-attr]
    est: list[list[np.ndarray]] = [[] for _ in range(h)]
    delay: list[list[np.ndarray]] = [[] for _ in range(h)]
    now: list[list[np.ndarray]] = [[] for _ in range(h)]
    then: list[list[np.ndarray]] = [[] for _ in range(h)]
    for d in held_out:
        goal = np.array([*d.pose[-1, :2], 1e-3]) if nav.destination in ("goal", "graph") else None
        r = nav.recall(d.perception, goal=goal)
        steer = d.motor[:, 1]
        for i in range(h):
            e = r["estimates"][i:, i, 1]
            est[i].append(e)
            delay[i].append(r["estimates"][: len(steer) - i, 0, 1])
            now[i].append(steer[i:])
            then[i].append(steer[: len(steer) - i])
    out = []
    for i in range(h):
        e, a, b, z = (np.concatenate(x[i]) for x in (est, now, then, delay))
        out.append(
            {
                "bank": i,
                "corr_now": corr(e, a),
                "corr_then": corr(e, b),
                "rms_now": rms(e, a),
                "rms_then": rms(e, b),
                "corr_delay": corr(z, a),
                "rms_delay": rms(z, a),
            }
        )
    return out
