"""A Gymnasium environment over psdm's simulator (`pip install predictive-sdm[gym]`).

    import gymnasium as gym
    import psdm.gym  # registers psdm/Navigate-v0
    env = gym.make("psdm/Navigate-v0", arena="my_arena.toml", goal="A")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Each step is one step of psdm's trials (`psdm.Episode`, the stepping `run_trial`
loops over), so a psdm Navigator driven through the environment gives the
trajectory `run_trial` gives with the same noise seed. docs/ecosystem.md
describes the spaces, the reward and the ends of an episode.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

import psdm
from psdm import starts
from psdm.body import range_finder, sensor_kinds
from psdm.geodesic import Geodesic

ENV_ID = "psdm/Navigate-v0"
_F64 = npt.NDArray[np.float64]


def _arena(arena: str | Path | psdm.Arena | None) -> psdm.Arena:
    if arena is None:
        return psdm.example_arena("aliasing")
    if isinstance(arena, psdm.Arena):
        return arena
    return psdm.Arena.load(arena)


def perception_bounds(arena: psdm.Arena) -> tuple[_F64, _F64]:
    """The true bounds of the robot's perception values, group by group of its
    layout: log10(1 + I / reference) >= 0 for the photoreceptors and the IR
    receivers, with no finite upper bound (the intensity grows as 1/r^2 near a
    source and the noise is a multiplicative Gaussian; Gymnasium's checker warns
    about an infinite bound, and a finite one would be false); the tilted
    receptors' greys in [0, 1] (noise is clamped there) or the configured obstacle
    value; a range finder's bins in [min_range_m, max_range_m]."""
    tilted_high = max(1.0, float(arena.config["sensors"]["obstacle_value"]))
    low = np.zeros(arena.perception_dim)
    high = np.full_like(low, np.inf)
    scanner = range_finder(arena)
    for name, start, stop, _ in arena.perception_layout:
        if name == "tilted":
            high[start:stop] = tilted_high
        elif name == "range" and scanner is not None:
            low[start:stop] = scanner["min_range_m"]
            high[start:stop] = scanner["max_range_m"]
    return low, high


class NavigateEnv(gym.Env[Any, _F64]):
    """Drive the robot to a goal in an arena.

    Parameters: `arena` (a path, an Arena, or None for the example aliasing arena),
    `goal` (a route name, "home", or (x, y, radius)), `start` (None: drawn at
    every reset as the aliasing suite draws its starts, the route's start pose
    jittered; toward home or a region, anywhere free), `noise` (the sensor and
    actuator noise of every trial), `reflexes` (the seed's collision recovery and
    obstacle avoidance act before the agent's command, as in `run_trial`; False:
    the agent drives the motors), `max_steps` (None: the arena's trial limit),
    `observation` ("vector": the robot's perception values; "dict": also the pose
    and, for a body that has them, the bump switches), `collision_cost` (subtracted from the reward for every
    contact begun) and `render_mode` ("rgb_array"; no "human" window).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        arena: str | Path | psdm.Arena | None = None,
        goal: str | tuple[float, float, float] = "A",
        start: tuple[float, float, float] | None = None,
        noise: bool = True,
        reflexes: bool = True,
        max_steps: int | None = None,
        observation: str = "vector",
        collision_cost: float = 1.0,
        render_mode: str | None = None,
    ) -> None:
        self.arena = _arena(arena)
        if observation not in ("vector", "dict"):
            raise psdm.ParameterError(f"observation: expected 'vector' or 'dict', got {observation!r}")
        if render_mode not in (None, "rgb_array"):
            raise psdm.ParameterError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        if max_steps is not None and max_steps < 1:
            raise psdm.ParameterError(f"max_steps: expected an integer >= 1, got {max_steps}")
        if not math.isfinite(collision_cost):
            raise psdm.ParameterError(f"collision_cost: expected a finite number, got {collision_cost}")
        self.goal = goal
        if isinstance(goal, str):
            try:
                self.goal_region = self.arena.goal_region(goal)
            except psdm.ParameterError as e:
                raise psdm.ParameterError(f"goal: {e}") from None
            self.other_goals = self.arena.rival_goals(goal)
        else:
            self.goal_region = (float(goal[0]), float(goal[1]), float(goal[2]))
            self.other_goals = []
        self.start = start
        self.noise = noise
        self.reflexes = reflexes
        self.max_steps = max_steps
        self.observation = observation
        self.collision_cost = float(collision_cost)
        self.render_mode = render_mode
        vmax, smax = self.arena.motor_limits
        self._bumps = "bumps" in sensor_kinds(self.arena)
        self.action_space = spaces.Box(np.array([-vmax, -smax]), np.array([vmax, smax]), dtype=np.float64)
        low, high = perception_bounds(self.arena)
        perception = spaces.Box(low, high, dtype=np.float64)
        if observation == "vector":
            self.observation_space: spaces.Space[Any] = perception
        else:
            w, h = self.arena.size
            pose = spaces.Box(np.array([0.0, 0.0, -math.pi]), np.array([w, h, math.pi]), dtype=np.float64)
            self.observation_space = spaces.Dict(
                {"perception": perception, "pose": pose}
                # The bump switches, for a body that has them.
                | ({"bumps": spaces.MultiBinary(5)} if self._bumps else {})
            )
        self._geodesic = Geodesic(self.arena, self.goal_region[:2])
        self._episode: psdm.Episode | None = None
        self._background: npt.NDArray[np.uint8] | None = None

    # -- the episode ---------------------------------------------------------

    def _draw_start(self) -> tuple[float, float, float]:
        if self.start is not None:
            return (float(self.start[0]), float(self.start[1]), float(self.start[2]))
        rng = self.np_random
        if isinstance(self.goal, str) and self.goal in self.arena.route_names:
            pose = starts.route_start(self.arena, self.goal, 1, rng)[0]
        else:
            pose = starts.anywhere(self.arena, 1, rng, self.goal_region[:2])[0]
        return (float(pose[0]), float(pose[1]), float(pose[2]))

    def _observe(self) -> Any:
        assert self._episode is not None
        r = self._episode.sense()
        self._readings = r
        if self.observation == "vector":
            return np.array(r.perception)
        pose = np.array(self._episode.pose)
        obs = {"perception": np.array(r.perception), "pose": pose}
        return obs | ({"bumps": np.array(r.bump, dtype=np.int8)} if self._bumps else {})

    def _path_to_goal(self) -> float:
        assert self._episode is not None
        x, y, _ = self._episode.pose
        d = self._geodesic.length((x, y), self.goal_region[2])
        return d if math.isfinite(d) else math.hypot(x - self.goal_region[0], y - self.goal_region[1])

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """A new trial. `options` may give a "start" pose for this episode only."""
        super().reset(seed=seed)
        start = (options or {}).get("start") or self._draw_start()
        noise_seed = int(self.np_random.integers(0, 2**63 - 1)) if self.noise else None
        self._episode = psdm.Episode(
            self.arena,
            start,
            goal=self.goal,
            other_goals=self.other_goals,
            seed=noise_seed,
            max_steps=self.max_steps,
        )
        self.noise_seed = noise_seed
        self._distance = self._path_to_goal()
        obs = self._observe()
        return obs, {"pose": self._episode.pose, "noise_seed": noise_seed, "path_to_goal_m": self._distance}

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """One step of the trial: the reward is the progress made along the shortest
        free path to the goal (metres), less `collision_cost` for a contact begun."""
        if self._episode is None:
            raise psdm.ParameterError("step: call reset() first")
        behaviour, command, collision = self._episode.act(np.asarray(action, dtype=np.float64), reflexes=self.reflexes)
        distance = self._path_to_goal()
        reward = (self._distance - distance) - self.collision_cost * float(collision)
        self._distance = distance
        ep = self._episode
        terminated = ep.reached is not None
        truncated = ep.done and not terminated
        info = {
            "reached": ep.reached,
            "outcome": ep.outcome if ep.done and ep.outcome else ("timeout" if ep.done else None),
            "behaviour": behaviour,
            "command": command,
            "collision": collision,
            "pose": ep.pose,
            "path_to_goal_m": distance,
        }
        return self._observe(), float(reward), terminated, truncated, info

    def result(self) -> psdm.TrialResult:
        """The episode so far as a TrialResult (poses, perceptions, commands, behaviours)."""
        if self._episode is None:
            raise psdm.ParameterError("result: call reset() first")
        return self._episode.result()

    # -- rendering -----------------------------------------------------------

    def render(self) -> npt.NDArray[np.uint8] | None:
        """With render_mode="rgb_array": the arena from above, (H, W, 3) uint8 at
        `PIXELS_PER_M` (floor greys, obstacles, goals, light, beacons, the robot)."""
        if self.render_mode != "rgb_array":
            return None
        image = self._static().copy()
        if self._episode is not None:
            self._draw_robot(image, self._episode.pose)
        return image

    PIXELS_PER_M = 40.0

    def _grid(self) -> tuple[_F64, _F64]:
        w, h = self.arena.size
        nx, ny = max(1, round(w * self.PIXELS_PER_M)), max(1, round(h * self.PIXELS_PER_M))
        xs = (np.arange(nx) + 0.5) / self.PIXELS_PER_M
        ys = h - (np.arange(ny) + 0.5) / self.PIXELS_PER_M  # row 0 is the top
        return np.meshgrid(xs, ys)

    def _static(self) -> npt.NDArray[np.uint8]:
        if self._background is not None:
            return self._background
        X, Y = self._grid()
        grey = np.full(X.shape, self.arena.floor_grey)
        for (x0, y0, x1, y1), g in self.arena.patches:
            grey[(X >= x0) & (X <= x1) & (Y >= y0) & (Y <= y1)] = g
        image = np.repeat((255 * np.clip(grey, 0, 1))[..., None], 3, axis=2)
        for poly in self.arena.obstacles:
            image[_inside(poly, X, Y)] = (60, 60, 70)
        goals = [self.goal_region] + [self.arena.goal_region(g) for g in self.other_goals]
        for i, (gx, gy, gr) in enumerate(goals):
            ring = np.abs(np.hypot(X - gx, Y - gy) - gr) < 1.5 / self.PIXELS_PER_M
            image[ring] = (40, 160, 40) if i == 0 else (200, 60, 60)
        if self.arena.light:
            lx, ly, _ = self.arena.light
            image[np.hypot(X - lx, Y - ly) < 0.12] = (250, 210, 40)
        for bx, by, _ in self.arena.beacons:
            image[np.hypot(X - bx, Y - by) < 0.08] = (140, 60, 200)
        self._background = image.astype(np.uint8)
        return self._background

    def _draw_robot(self, image: npt.NDArray[np.uint8], pose: tuple[float, float, float]) -> None:
        robot = self.arena.config["robot"]
        L, W, off = robot["length_m"], robot["width_m"], robot["body_offset_m"]
        x, y, th = pose
        cx, cy = x + off * math.cos(th), y + off * math.sin(th)
        c, s = math.cos(th), math.sin(th)
        corners = np.array([[cx + c * a - s * b, cy + s * a + c * b] for a, b in _box(L, W)])
        X, Y = self._grid()
        image[_inside(corners, X, Y)] = (30, 90, 220)
        nose = np.hypot(X - (cx + c * L / 2), Y - (cy + s * L / 2)) < 0.04
        image[nose] = (250, 250, 250)


def _box(length: float, width: float) -> list[tuple[float, float]]:
    return [(length / 2, width / 2), (-length / 2, width / 2), (-length / 2, -width / 2), (length / 2, -width / 2)]


def _inside(poly: npt.ArrayLike, X: _F64, Y: _F64) -> npt.NDArray[np.bool_]:
    """Even-odd point-in-polygon over a grid."""
    P = np.asarray(poly, dtype=np.float64)
    inside = np.zeros(X.shape, dtype=bool)
    for (x0, y0), (x1, y1) in zip(P, np.roll(P, -1, axis=0), strict=True):
        crosses = (y0 > Y) != (y1 > Y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x0 + (Y - y0) * (x1 - x0) / (y1 - y0)
        inside ^= crosses & (X < xc)
    return inside


def register() -> None:
    """Registers psdm/Navigate-v0 with Gymnasium (done on import; idempotent)."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="psdm.gym:NavigateEnv")


register()
