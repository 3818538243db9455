"""docs/results.md, "The seed's banks": the measurements behind the seed's
predictive memory's gain beta and its fusion weights gamma.

    .venv/bin/python scripts/seed_banks.py beta     # beta x epochs on the sweep's L = 0 and 0.5 m forks
    .venv/bin/python scripts/seed_banks.py gamma    # gamma fitted on held-out demonstrations, L = 0

`beta`: for each (beta, epochs) the sweep suite on the two shortest forks, seeds
0-2, 25 trials per route, the seed's predictive-h8-uniform, -h16-uniform and
-h16-learned; one row per setting, the best method at each length.

`gamma`: predictive-h16 on the L = 0 fork, per seed: two memories each trained on
half the demonstrations (alternate ones) recall the other half; gamma is the
non-negative least squares of m_t on the 17 bank estimates over both halves,
normalised; the memory trained on all the demonstrations with that gamma then
drives the route starts (25 per route).
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np
from scipy.optimize import nnls

import psdm
from psdm import starts
from psdm.experiments.forks import fork_toml
from psdm.experiments.methods import Method, build_navigator
from psdm.experiments.protocol import PROTOCOL
from psdm.experiments.suites import run_suite
from psdm.experiments.training import record_demos

SEEDS = (0, 1, 2)
METHODS = ("predictive-h8-uniform", "predictive-h16-uniform", "predictive-h16-learned")


def beta_table() -> None:
    print("| beta | epochs | L = 0 | L = 0.5 m |")
    print("|---|---|---|---|")
    for epochs in (1, 3):
        for beta in (0.02, 0.05, 0.2, 0.5, 0.9):
            p = replace(
                PROTOCOL,
                beta=beta,
                epochs=epochs,
                sweep_lengths_m=(0.0, 0.5),
                sweep_trials_per_route=25,
                methods=METHODS,
            )
            rates: dict[tuple[str, float], list[float]] = {}
            for seed in SEEDS:
                for row in run_suite("sweep", seed=seed, protocol=p)["results"]:
                    rates.setdefault((row["method"], row["shared_length_m"]), []).append(row["success_rate"])
            cells = []
            for length in (0.0, 0.5):
                best = max(METHODS, key=lambda m: np.mean(rates[(m, length)]))
                cells.append(f"{100 * np.mean(rates[(best, length)]):.0f}% ({best.removeprefix('predictive-')})")
            print(f"| {beta:g} | {epochs} | {cells[0]} | {cells[1]} |", flush=True)


def gamma_heldout(history: int = 16, shared_m: float = 0.0) -> None:
    arena = psdm.Arena.from_toml(fork_toml(shared_m), f"fork-{shared_m:g}m")
    dt = arena.config["robot"]["dt_secs"]
    method = Method(f"predictive-h{history}-uniform", "predictive", history, "uniform")
    pooled = []
    for seed in SEEDS:
        demos, _ = record_demos(arena, seed, PROTOCOL)
        rows, targets = [], []
        for train, held in ((demos[0::2], demos[1::2]), (demos[1::2], demos[0::2])):
            nav = build_navigator(method, train, seed=seed, dt_secs=dt)
            for d in held:
                est = nav.recall(d.perception)["estimates"][history:]  # (T - H, H + 1, 2)
                for c in range(2):
                    rows.append(est[:, :, c])
                    targets.append(d.motor[history:, c])
        g, _ = nnls(np.concatenate(rows), np.concatenate(targets))
        g = g / g.sum()
        fused = replace(method, gamma=list(g))  # type: ignore[arg-type]
        nav = build_navigator(fused, demos, seed=seed, dt_secs=dt)
        rng = np.random.default_rng(seed)
        ok = n = 0
        for r in arena.route_names:
            poses = starts.route_start(
                arena, r, 25, rng, jitter_m=PROTOCOL.start_jitter_m, jitter_deg=PROTOCOL.start_jitter_deg
            )
            out = psdm.run_trials(arena, nav, poses, goal=r, other_goals=arena.rival_goals(r), seeds=seed)
            ok += sum(t.outcome == "success" for t in out)
            n += len(out)
        pooled.append(ok / n)
        print(f"seed {seed}: gamma {np.round(g, 2).tolist()}, success {100 * ok / n:.0f}%", flush=True)
    print(f"pooled: {100 * np.mean(pooled):.0f}%")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("beta", "gamma"))
    if ap.parse_args().what == "beta":
        beta_table()
    else:
        gamma_heldout()
