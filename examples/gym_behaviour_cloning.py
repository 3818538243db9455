"""Behaviour cloning on the Gymnasium environment, against a psdm Navigator.

Both learn from the same teleoperation demonstrations of the example aliasing
arena (the teacher's drives, recorded with noise): psdm Navigators trained as
the aliasing suite trains them (the seed's predictive memory, history 8, and the
same told the goal) and a behaviour-cloning policy, scikit-learn's MLPRegressor
from the perception alone to (speed, steering). Both then drive through
`psdm/Navigate-v0` from starts the environment draws, with the seed's reflexes.
stable-baselines3 and imitation need torch, which cannot be installed on this
project's machines (its PyPI wheels bring CUDA); the environment is the standard
Gymnasium API they take. Needs `pip install predictive-sdm[gym,sklearn]`; about a minute.

    .venv/bin/python examples/gym_behaviour_cloning.py [--episodes 20]
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
from sklearn.neural_network import MLPRegressor
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

import psdm.gym  # noqa: F401  (registers psdm/Navigate-v0)
from psdm.experiments import PROTOCOL
from psdm.experiments.methods import METHODS, build_navigator
from psdm.experiments.suites import builtin_arena
from psdm.experiments.training import record_demos


def drive(env: gym.Env, act, reset, episodes: int, seed: int) -> dict[str, int]:
    outcomes: dict[str, int] = {}
    for e in range(episodes):
        obs, _ = env.reset(seed=seed + e)
        reset()
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(act(obs))
            done = terminated or truncated
        key = "success" if info["reached"] == env.unwrapped.goal else (info["outcome"] or "timeout")
        outcomes[key] = outcomes.get(key, 0) + 1
    return outcomes


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=20, help="episodes per route and policy")
    args = ap.parse_args()
    path = builtin_arena("aliasing")
    arena = psdm.Arena.load(path)
    demos, _ = record_demos(arena, 0, PROTOCOL)
    dt = arena.config["robot"]["dt_secs"]
    navs = {
        name: build_navigator(next(m for m in METHODS if m.name == name), demos, seed=0, dt_secs=dt)
        for name in ("predictive-h8-uniform", "predictive-h8-uniform-goal")
    }
    X = np.concatenate([d.perception for d in demos])
    Y = np.concatenate([d.motor for d in demos])
    bc = make_pipeline(StandardScaler(), MLPRegressor(hidden_layer_sizes=(64, 64), max_iter=300, random_state=0)).fit(
        X, Y
    )
    print(f"{len(demos)} demonstrations, {len(X):,} steps; {args.episodes} episodes per route")
    print(f"| route | {' | '.join(navs)} | behaviour cloning (MLP) |")
    print("|---|---|---|---|")
    fmt = lambda o: ", ".join(f"{k} {v}" for k, v in sorted(o.items()))  # noqa: E731
    for route in arena.route_names:
        env = gym.make("psdm/Navigate-v0", arena=path, goal=route)
        cells = []
        for nav in navs.values():
            nav.set_goal(arena.goal(route))
            cells.append(fmt(drive(env, nav.act, nav.reset, args.episodes, seed=100)))
        cells.append(fmt(drive(env, lambda o: bc.predict(o[None])[0], lambda: None, args.episodes, seed=100)))
        print(f"| {route} | {' | '.join(cells)} |", flush=True)


if __name__ == "__main__":
    main()
