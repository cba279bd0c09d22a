"""A `.tw` world as a Gymnasium environment.

Actions are the world's primitives (``Discrete``, in the order of ``World.primitives``).
``info["action_mask"]`` marks the ones available in the current state (an ``int8`` array); an
unavailable primitive leaves the state as it is, as a wasted step. The observation is the
world's ``observe`` block (``Box``, ``float32``). The episode terminates, with reward 1, when
the world's goal holds; every other step gives 0. ``render()`` draws the state as
``tsc render`` does (``render_mode="rgb_array"``).
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym
import numpy as np

from ._tsc import World


class WorldEnv(gym.Env):
    """The world in ``path`` (or a checked :class:`tsc.World`) as a Gymnasium environment."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 8}

    def __init__(
        self,
        path: Optional[str] = None,
        world: Optional[World] = None,
        render_mode: Optional[str] = None,
        max_episode_steps: Optional[int] = None,
    ):
        if world is None:
            if path is None:
                raise ValueError("WorldEnv needs a path or a world")
            world = World.load(str(path))
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: only 'rgb_array' is drawn")
        self.world = world
        self.render_mode = render_mode
        self.max_episode_steps = max_episode_steps
        self._sim = world.simulator()
        n = len(world.primitives)
        self.action_space = gym.spaces.Discrete(n)
        # Bounds from the world: an interval analysis of the observe block over every value
        # the world's statements can give a slot (infinite where a value is unbounded).
        bounds = np.array(world.observation_bounds, dtype=np.float64).reshape(-1, 2)
        self.observation_space = gym.spaces.Box(
            low=bounds[:, 0].astype(np.float32),
            high=bounds[:, 1].astype(np.float32),
            dtype=np.float32,
        )
        self._steps = 0
        self._started = False
        self._bits = np.left_shift(1, np.arange(n, dtype=np.int64))

    # -- helpers ---------------------------------------------------------------------------
    def _mask(self) -> np.ndarray:
        return (np.bitwise_and(self._sim.available(), self._bits) != 0).astype(np.int8)

    def _obs(self, values) -> np.ndarray:
        return np.asarray(values, dtype=np.float32)

    # -- the Env interface -----------------------------------------------------------------
    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None:
            # Gymnasium's generator, seeded or not, picks the run's stream.
            seed = int(self.np_random.integers(0, 2**63 - 1))
        obs = self._sim.reset(int(seed))
        self._steps = 0
        self._started = True
        return self._obs(obs), {"action_mask": self._mask(), "goal": self._sim.goal()}

    def step(self, action):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        obs, goal, ran = self._sim.step(int(action))
        self._steps += 1
        truncated = (
            self.max_episode_steps is not None and self._steps >= self.max_episode_steps
        )
        info: dict[str, Any] = {"action_mask": self._mask(), "ran": ran, "goal": goal}
        return self._obs(obs), (1.0 if goal else 0.0), bool(goal), bool(truncated), info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        h, w, data = self._sim.render_rgba()
        return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()

    # -- beyond Gymnasium ------------------------------------------------------------------
    def random_action(self) -> Optional[int]:
        """A primitive chosen uniformly among the available ones from the run's own random
        stream, as ``tsc simulate --policy random`` chooses (``None`` when none is)."""
        return self._sim.random_action()

    def step_many(self, actions):
        """Runs ``actions`` in turn as :meth:`step` does, in one call, stopping after the step
        that reaches the goal: ``(observations (steps, k) float32, terminated (steps,) bool,
        ran (steps,) bool)``; ``info["action_mask"]`` of the last state is ``action_mask()``."""
        if not self._started:
            raise RuntimeError("call reset() before step_many()")
        acts = np.asarray(actions, dtype=np.int64).tolist()
        obs, goals, ran, steps = self._sim.step_many(acts)
        self._steps += steps
        k = self.observation_space.shape[0]
        return (
            np.frombuffer(obs, dtype=np.float32).reshape(steps, k),
            np.frombuffer(goals, dtype=np.uint8).astype(bool),
            np.frombuffer(ran, dtype=np.uint8).astype(bool),
        )

    def action_mask(self) -> np.ndarray:
        """The primitives available in the current state (``int8``, 1: available)."""
        return self._mask()

    def run_random(self, n: int):
        """``n`` steps of :meth:`random_action`, in Rust (stopping at the goal or where no
        primitive is available): ``(steps run, goal reached)``."""
        return self._sim.run_random(int(n))


class OptionsEnv(gym.Env):
    """The world with options as its actions: each step runs one option o(p, t) to its end
    (``p`` repeated while available, until ``t`` becomes newly available; ``t`` ``None``: until
    ``p`` stops), as ``tsc simulate --options`` runs them, from the run's own random stream.

    ``options`` lists ``(p, t)`` by primitive name; by default the ones option discovery finds
    with ``discovery_seed`` (``tsc.discover``). ``info["action_mask"]`` marks the options that
    can start (their primitive is available); one that cannot start is a wasted step
    (``info["ended"] == "cannot-start"``). Reward 1 and termination when the goal holds.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        path: Optional[str] = None,
        world: Optional[World] = None,
        options=None,
        discovery_seed: int = 0,
        render_mode: Optional[str] = None,
        max_episode_options: Optional[int] = None,
    ):
        self._inner = WorldEnv(path=path, world=world, render_mode=render_mode)
        self.world = self._inner.world
        self.render_mode = render_mode
        prims = self.world.primitives
        if options is None:
            options = [(o["primitive"], o["until"]) for o in self.world.discover(discovery_seed)]
        index = {p: i for i, p in enumerate(prims)}
        self.options = []
        for p, t in options:
            for name in (p,) if t is None else (p, t):
                if name not in index:
                    raise ValueError(f"option ({p}, {t}): the world has no primitive {name!r}")
            self.options.append((p, t))
        self._ids = [(index[p], None if t is None else index[t]) for p, t in self.options]
        self.action_space = gym.spaces.Discrete(len(self.options))
        self.observation_space = self._inner.observation_space
        self.max_episode_options = max_episode_options
        self._count = 0

    def _mask(self) -> np.ndarray:
        av = self._inner._sim.available()
        return np.array([(av >> p) & 1 for p, _ in self._ids], dtype=np.int8)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2**63 - 1))
        obs, info = self._inner.reset(seed=int(seed))
        self._count = 0
        info["action_mask"] = self._mask()
        return obs, info

    def step(self, action):
        p, t = self._ids[int(action)]
        obs, goal, ended, steps = self._inner._sim.run_option(p, t)
        self._count += 1
        truncated = (
            self.max_episode_options is not None and self._count >= self.max_episode_options
        )
        info = {"action_mask": self._mask(), "ended": ended, "primitive_steps": steps,
                "goal": goal}
        return (np.asarray(obs, dtype=np.float32), 1.0 if goal else 0.0, bool(goal),
                bool(truncated), info)

    def render(self):
        return self._inner.render()


def make_env(path: str, seed: Optional[int] = None, **kwargs) -> WorldEnv:
    """The world in ``path`` as a Gymnasium environment (reset once with ``seed`` when given)."""
    env = WorldEnv(path=path, **kwargs)
    if seed is not None:
        env.reset(seed=seed)
    return env
