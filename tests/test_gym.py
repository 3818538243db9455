"""psdm.gym: the Gymnasium environment against psdm's own trials, Gymnasium's
environment checker, the reward's definition, raw control, rendering."""

from __future__ import annotations

import math

import numpy as np
import pytest

import psdm
from psdm.experiments.suites import builtin_arena

from conftest import extra

gym = extra("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import psdm.gym  # noqa: E402,F401  (registers psdm/Navigate-v0)

ARENA = builtin_arena("aliasing")


@pytest.fixture(scope="module")
def navigator():
    arena = psdm.Arena.load(ARENA)
    demos = [arena.record(r, noise=True, seed=i) for i, r in enumerate(arena.route_names)]
    return psdm.Navigator.fit(psdm.PredictiveSDM(locations=400, history=4, seed=0), demos)


@pytest.mark.filterwarnings("ignore:.*maximum value is infinity")  # the true bound: see perception_bounds
def test_the_environment_passes_gymnasiums_checker():
    for observation in ("vector", "dict"):
        for render_mode in (None, "rgb_array"):
            env = gym.make(
                "psdm/Navigate-v0",
                arena=ARENA,
                goal="B",
                observation=observation,
                max_steps=50,
                render_mode=render_mode,
            ).unwrapped
            check_env(env, skip_render_check=False)


# The action is the robot's own (v m/s, omega rad/s), not a normalised box.
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space")
def test_a_laser_body_passes_gymnasiums_checker_with_its_own_spaces():
    arena = psdm.example_arena_path("lidar-aliasing")
    for observation in ("vector", "dict"):
        env = gym.make(
            "psdm/Navigate-v0", arena=arena, goal="B", observation=observation, max_steps=50, render_mode="rgb_array"
        ).unwrapped
        check_env(env, skip_render_check=False)
    env = gym.make("psdm/Navigate-v0", arena=arena, goal="A")
    # A differential drive: (v m/s, omega rad/s); 24 range bins in [0.12, 3.5] m.
    np.testing.assert_array_equal(env.action_space.high, [0.22, 2.84])
    obs, _ = env.reset(seed=1)
    assert obs.shape == (24,) and env.observation_space.contains(obs)
    assert np.all(env.observation_space.low == 0.12) and np.all(env.observation_space.high == 3.5)


def test_spaces_are_the_robots():
    env = gym.make("psdm/Navigate-v0", arena=ARENA)
    robot = psdm.Arena.load(ARENA).config["robot"]
    np.testing.assert_array_equal(env.action_space.high, [robot["max_speed_m_per_s"], robot["max_steering_rad"]])
    np.testing.assert_array_equal(env.action_space.low, -env.action_space.high)
    obs, _ = env.reset(seed=3)
    assert obs.shape == (16,) and env.observation_space.contains(obs)
    assert np.all(env.observation_space.low == 0) and np.all(env.observation_space.high[6:12] == 1.0)


def test_a_navigator_driven_through_the_env_is_the_trial_run_trial_runs(navigator):
    """Same seed, same trajectory: every pose and command of run_trial's trial."""
    env = gym.make("psdm/Navigate-v0", arena=ARENA, goal="C")
    obs, info = env.reset(seed=11)
    start, noise_seed = info["pose"], info["noise_seed"]
    nav = navigator
    nav.reset()
    nav.set_goal(psdm.Arena.load(ARENA).goal("C"))
    poses = [start]
    terminated = truncated = False
    while not (terminated or truncated):
        action = nav.act(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        poses.append(info["pose"])
    arena = psdm.Arena.load(ARENA)
    ref = psdm.run_trial(arena, navigator, start, goal="C", other_goals=arena.rival_goals("C"), seed=noise_seed)
    assert len(poses) > 20
    np.testing.assert_array_equal(np.array(poses), ref.poses)
    got = env.unwrapped.result()
    np.testing.assert_array_equal(got.motors, ref.motors)
    assert got.outcome == ref.outcome and list(got.behaviours) == list(ref.behaviours)
    assert terminated == (ref.outcome in ("success", "wrong_goal"))
    if terminated:
        assert info["reached"] == ("C" if ref.outcome == "success" else ref.reached)


def test_the_reward_is_progress_along_the_shortest_path_less_the_collision_cost():
    from psdm.geodesic import Geodesic

    arena = psdm.Arena.load(ARENA)
    env = gym.make("psdm/Navigate-v0", arena=ARENA, goal="A", collision_cost=2.5, noise=False).unwrapped
    geo = Geodesic(arena, arena.goal("A")[:2])
    radius = arena.goal("A")[2]
    obs, info = env.reset(seed=0)
    before = geo.length(info["pose"][:2], radius)
    rng = np.random.default_rng(0)
    for _ in range(40):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 2) * env.action_space.high)
        after = geo.length(info["pose"][:2], radius)
        assert reward == pytest.approx((before - after) - 2.5 * info["collision"], abs=1e-12)
        before = after
        if terminated or truncated:
            break


def test_without_reflexes_the_agent_drives_the_motors_and_contacts_are_counted():
    arena = psdm.Arena.load(ARENA)
    w, h = arena.size
    # Facing the west wall, close to it: full speed ahead.
    start = (0.45, h / 2, math.pi)
    assert not arena.collides(start)
    for reflexes in (True, False):
        env = gym.make("psdm/Navigate-v0", arena=ARENA, goal="A", start=start, reflexes=reflexes, noise=False).unwrapped
        env.reset(seed=0)
        behaviours, collisions = set(), 0
        for _ in range(30):
            _, _, term, trunc, info = env.step(np.array([0.4, 0.0]))
            behaviours.add(info["behaviour"])
            collisions += info["collision"]
            if not reflexes:
                assert info["command"] == (0.4, 0.0)
        if reflexes:
            assert behaviours & {"avoidance", "recovery"}
        else:
            assert behaviours == {"navigation"} and collisions == 1  # pushes on the wall: one contact begun


def test_max_steps_truncates_and_reset_draws_starts_as_the_suite_does():
    env = gym.make("psdm/Navigate-v0", arena=ARENA, goal="D", max_steps=5)
    env.reset(seed=1)
    for _ in range(5):
        _, _, terminated, truncated, info = env.step(np.zeros(2))
    assert truncated and not terminated and info["outcome"] == "timeout"
    with pytest.raises(psdm.ParameterError, match="ended"):
        env.step(np.zeros(2))
    arena = psdm.Arena.load(ARENA)
    sx, sy, _ = arena.start_pose("D")
    poses = [env.reset(seed=s)[1]["pose"] for s in range(20)]
    assert all(abs(x - sx) <= 0.15 + 1e-9 and abs(y - sy) <= 0.15 + 1e-9 for x, y, _ in poses)
    assert len({p for p in poses}) == 20
    assert env.reset(seed=4)[1]["pose"] == env.reset(seed=4)[1]["pose"]


def test_rgb_array_shows_the_robot_where_it_is():
    env = gym.make("psdm/Navigate-v0", arena=ARENA, goal="A", render_mode="rgb_array", noise=False)
    env.reset(seed=0)
    img = env.render()
    ppm = psdm.gym.NavigateEnv.PIXELS_PER_M
    w, h = psdm.Arena.load(ARENA).size
    assert img.dtype == np.uint8 and img.shape == (round(h * ppm), round(w * ppm), 3)
    x, y, _ = env.unwrapped._episode.pose
    body = np.argwhere(np.all(img == (30, 90, 220), axis=2))
    assert len(body) > 20
    cy, cx = body.mean(0)
    assert math.hypot((cx + 0.5) / ppm - x, h - (cy + 0.5) / ppm - y) < 0.3


def test_bad_arguments_are_parameter_errors():
    for kw, what in (
        (dict(observation="pixels"), "observation"),
        (dict(render_mode="human"), "render_mode"),
        (dict(max_steps=0), "max_steps"),
    ):
        with pytest.raises(psdm.ParameterError, match=what):
            psdm.gym.NavigateEnv(arena=ARENA, **kw)
    with pytest.raises(psdm.ParameterError, match="goal"):
        psdm.gym.NavigateEnv(arena=ARENA, goal="Z")


def test_the_environment_depends_on_the_simulator_not_on_the_suites():
    """psdm.gym draws its starts from psdm.starts and its reward's paths from
    psdm.geodesic: importing it loads nothing of psdm.experiments."""
    import subprocess
    import sys

    code = "import sys, psdm.gym; print(sorted(m for m in sys.modules if m.startswith('psdm.experiments')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]", out
