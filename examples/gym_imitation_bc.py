"""imitation's behaviour cloning (stable-baselines3 policies, torch) on the
Gymnasium environment, against a psdm Navigator trained on the same drives.

Not run in CI: imitation 1.0 brings torch with its CUDA libraries (6.2 GB
installed) and pins gymnasium 0.29 and stable-baselines3 2.2. In its own
environment (docs/ecosystem.md):

    python -m venv /tmp/il && /tmp/il/bin/pip install imitation typer drawsvg
    PYTHONPATH=python /tmp/il/bin/python examples/gym_imitation_bc.py [--episodes 10]

(PYTHONPATH=python uses this checkout's built extension; `pip install .` works too.)
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
from imitation.algorithms import bc
from imitation.data import rollout
from imitation.data.types import Trajectory

import psdm.gym  # noqa: F401  (registers psdm/Navigate-v0)
from psdm.experiments import PROTOCOL
from psdm.experiments.methods import METHODS, build_navigator
from psdm.experiments.suites import builtin_arena
from psdm.experiments.training import record_demos


def outcomes(env: gym.Env, act, reset, episodes: int, seed: int) -> str:
    counts: dict[str, int] = {}
    for e in range(episodes):
        obs, _ = env.reset(seed=seed + e)
        reset()
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(act(obs))
            done = terminated or truncated
        key = "success" if info["reached"] == env.unwrapped.goal else (info["outcome"] or "timeout")
        counts[key] = counts.get(key, 0) + 1
    return ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--epochs", type=int, default=20)
    args = ap.parse_args()
    path = builtin_arena("aliasing")
    arena = psdm.Arena.load(path)
    demos, _ = record_demos(arena, 0, PROTOCOL)
    env = gym.make("psdm/Navigate-v0", arena=path, goal="A")
    # The teacher's drives as imitation's trajectories: observations one longer than actions.
    trajs = [
        Trajectory(obs=np.vstack([d.perception, d.perception[-1:]]), acts=d.motor, infos=None, terminal=True)
        for d in demos
    ]
    rng = np.random.default_rng(0)
    trainer = bc.BC(
        observation_space=env.observation_space,
        action_space=env.action_space,
        demonstrations=rollout.flatten_trajectories(trajs),
        rng=rng,
    )
    trainer.train(n_epochs=args.epochs, progress_bar=False)
    nav = build_navigator(
        next(m for m in METHODS if m.name == "predictive-h8-uniform-goal"),
        demos,
        seed=0,
        dt_secs=arena.config["robot"]["dt_secs"],
    )
    print(f"{len(demos)} demonstrations; {args.episodes} episodes per route")
    print("| route | psdm predictive-h8-uniform-goal | imitation BC (MLP policy) |")
    print("|---|---|---|")
    for route in arena.route_names:
        env = gym.make("psdm/Navigate-v0", arena=path, goal=route)
        nav.set_goal(arena.goal(route))
        ours = outcomes(env, nav.act, nav.reset, args.episodes, 100)
        theirs = outcomes(
            env, lambda o: trainer.policy.predict(o, deterministic=True)[0], lambda: None, args.episodes, 100
        )
        print(f"| {route} | {ours} | {theirs} |", flush=True)


if __name__ == "__main__":
    main()
