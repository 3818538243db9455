"""Open loop, per motor bank of the predictive memory: does bank i predict the
action it exists to predict? Each predictive method is trained as the suites train
it (the protocol's demonstrations, seed S); then, on held-out recordings of the
same routes (other noise seeds), bank i's estimate from the perception p_{t-i} is
compared with the demonstrated action m_t (its target) and with m_{t-i} (the action
at the perception it was indexed with; a bank that copies bank 0 tracks this one).
Steering only (speed barely varies along a route). Prints one markdown row per
arena, history and bank: correlation and RMS with each, and of bank 0's estimate
from the same perception with m_t (the delay line that banks copied from bank 0
amounted to). A bank "predicts" when it is closer to m_t than bank 0 at the same
perception, in correlation and in RMS; "nearer m_t" says whether it is also closer
to m_t than to m_{t-i}, which an action with a persistent unforeseeable component
(the teacher's wander) denies even to the best predictor (psdm/experiments/banks.py).

    .venv/bin/python scripts/bank_diagnostic.py                 # the example arenas
    .venv/bin/python scripts/bank_diagnostic.py --arena my.toml --histories 8,16
    .venv/bin/python scripts/bank_diagnostic.py --histories 8 --knn    # and the k-NN regression

Exit status 1 if any bank i >= 1 does not predict (the check of docs/memories.md, "What the banks hold").
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

import psdm
from psdm.experiments.banks import bank_rows, corr, rms
from psdm.experiments.methods import Method, build_navigator
from psdm.experiments.protocol import PROTOCOL
from psdm.experiments.suites import builtin_arena
from psdm.experiments.training import record_demos

#: Held-out recordings are driven with seeds this far from the training seed's.
HELD_OUT_OFFSET = 7919


def knn_rows(demos: list, held_out: list, lags: tuple[int, ...] = (2, 4, 8), ks: tuple[int, ...] = (1, 10, 50)) -> None:
    """The same comparison for a k-nearest-neighbour regression of m_{tau+i} on the
    standardised p_tau over the training pairs (near the conditional mean for a
    large k): how close any predictor of these data gets to m_t and to m_{t-i}."""
    from scipy.spatial import cKDTree

    P = np.concatenate([d.perception for d in demos])
    mu, sd = P.mean(0), P.std(0) + 1e-12
    print("\n| lag i | k | corr with m_t | corr with m_{t-i} | RMS to m_t | RMS to m_{t-i} |")
    print("|---|---|---|---|---|---|")
    for i in lags:
        X = np.concatenate([(d.perception - mu) / sd for d in demos])
        Y = np.concatenate([d.motor[np.minimum(np.arange(len(d)) + i, len(d) - 1), 1] for d in demos])
        tree = cKDTree(X)
        for k in ks:
            est, now, then = [], [], []
            for d in held_out:
                _, idx = tree.query((d.perception - mu) / sd, k=k)
                pred = Y[idx].reshape(len(d), -1).mean(1)
                est.append(pred[: len(d) - i])
                now.append(d.motor[i:, 1])
                then.append(d.motor[: len(d) - i, 1])
            e, a, b = (np.concatenate(x) for x in (est, now, then))
            print(f"| {i} | {k} | {corr(e, a):.2f} | {corr(e, b):.2f} | {rms(e, a):.3f} | {rms(e, b):.3f} |")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--arena", type=Path, action="append", help="arena files (default: the example arenas)")
    ap.add_argument("--histories", default="2,4,8,16", help="histories of the predictive methods")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--held-out", type=int, default=3, help="held-out recordings per route")
    ap.add_argument("--knn", action="store_true", help="also the k-nearest-neighbour regression per arena")
    args = ap.parse_args()
    arenas = args.arena or [builtin_arena(s) for s in ("aliasing", "branching", "homing")]
    histories = [int(x) for x in args.histories.split(",")]
    print(
        "| arena | method | bank i | corr with m_t | corr with m_{t-i} | bank 0's corr with m_t"
        " | RMS to m_t | RMS to m_{t-i} | bank 0's RMS to m_t | predicts | nearer m_t |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    failures = 0
    for path in arenas:
        arena = psdm.Arena.load(path)
        demos, _ = record_demos(arena, args.seed, PROTOCOL)
        held_out, _ = record_demos(arena, args.seed + HELD_OUT_OFFSET, replace(PROTOCOL, demos_per_route=args.held_out))
        for hist in histories:
            method = Method(f"predictive-h{hist}-uniform", "predictive", hist, "uniform")
            nav = build_navigator(method, demos, seed=args.seed, dt_secs=arena.config["robot"]["dt_secs"])
            for row in bank_rows(nav, held_out)[1:]:
                ok = row["corr_now"] > row["corr_delay"] and row["rms_now"] < row["rms_delay"]
                nearer = row["corr_now"] > row["corr_then"] and row["rms_now"] < row["rms_then"]
                failures += not ok
                print(
                    f"| {arena.name} | {method.name} | {row['bank']} | {row['corr_now']:.2f} | {row['corr_then']:.2f}"
                    f" | {row['corr_delay']:.2f} | {row['rms_now']:.3f} | {row['rms_then']:.3f}"
                    f" | {row['rms_delay']:.3f} | {'yes' if ok else 'NO'} | {'yes' if nearer else 'no'} |"
                )
        if args.knn:
            print(f"\n{arena.name}:")
            knn_rows(demos, held_out)
    print(f"\n{failures} bank(s) predict m_t no better than bank 0 at the same perception", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
