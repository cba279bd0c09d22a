"""A Gymnasium environment written in Python, through tsc's whole pipeline.

Two floors joined by a ladder. The agent starts on the ground floor, near its left end; the
key lies upstairs; a locked door on the ground floor stands before the treasure room at the
right end. The agent must climb, take the key, come down, open the door and walk through.

The environment follows the contract `tsc.GymWorld` reads: discrete primitives, the
available ones as ``info["action_mask"]`` after every reset and step, a Box observation
(x, floor, has the key, door open). It knows nothing of tsc.

Run it (after ``pip install ./python``)::

    python python/examples/key_door_env.py

It discovers the options, explores, compiles a PPDDL domain, plans, and runs the plan's
options in this environment, printing what each pass gave.
"""

from __future__ import annotations

import sys

import gymnasium as gym
import numpy as np

LEFT, RIGHT, UP, DOWN, INTERACT = range(5)
PRIMITIVES = ["go_left", "go_right", "go_up", "go_down", "interact"]
VARIABLES = ["x", "floor", "has_key", "door_open"]


class KeyDoorEnv(gym.Env):
    """The ground floor spans cells 0-7, the upper floor 2-7; the ladder stands at 3, the key
    upstairs at 6, the door between cells 4 and 5 of the ground floor, the treasure at 7."""

    WIDTH = 8
    UPPER_LEFT = 2
    LADDER = 3
    KEY = 6
    DOOR = 5  # the door stands between DOOR - 1 and DOOR
    TREASURE = 7

    def __init__(self):
        self.action_space = gym.spaces.Discrete(len(PRIMITIVES))
        self.observation_space = gym.spaces.Box(
            low=np.zeros(4, dtype=np.float32),
            high=np.array([self.WIDTH - 1, 1, 1, 1], dtype=np.float32),
            dtype=np.float32,
        )
        self.goals_reached = 0
        self._state = (0, 0, 0, 0)

    def _mask(self) -> np.ndarray:
        x, floor, key, door = self._state
        left_end = self.UPPER_LEFT if floor == 1 else 0
        blocked = floor == 0 and x == self.DOOR - 1 and not door
        mask = np.zeros(len(PRIMITIVES), dtype=np.int8)
        mask[LEFT] = x > left_end
        mask[RIGHT] = x < self.WIDTH - 1 and not blocked
        mask[UP] = floor == 0 and x == self.LADDER
        mask[DOWN] = floor == 1 and x == self.LADDER
        mask[INTERACT] = (floor == 1 and x == self.KEY and not key) or (
            floor == 0 and x == self.DOOR - 1 and key and not door
        )
        return mask

    def _obs(self) -> np.ndarray:
        return np.array(self._state, dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        # Start noise: any of the first three cells of the ground floor.
        self._state = (int(self.np_random.integers(0, 3)), 0, 0, 0)
        return self._obs(), {"action_mask": self._mask()}

    def step(self, action):
        mask = self._mask()
        x, floor, key, door = self._state
        if mask[action]:
            if action == LEFT:
                x -= 1
            elif action == RIGHT:
                x += 1
            elif action == UP:
                floor = 1
            elif action == DOWN:
                floor = 0
            elif floor == 1:
                key = 1
            else:
                door = 1
        self._state = (x, floor, key, door)
        reached = floor == 0 and x == self.TREASURE
        self.goals_reached += int(reached)
        return self._obs(), -1.0, reached, False, {"action_mask": self._mask()}


def at_treasure(obs) -> bool:
    """The goal, on an observation: on the ground floor at the treasure."""
    return bool(obs[0] == KeyDoorEnv.TREASURE and obs[1] == 0)


def key_door_world(env=None):
    """The environment as a world for tsc's passes: its goal, and its primitives' and
    variables' names."""
    import tsc

    return tsc.GymWorld(
        env or KeyDoorEnv(),
        goal=at_treasure,
        primitives=PRIMITIVES,
        variables=VARIABLES,
        once=["interact"],
        reverse=[("go_left", "go_right"), ("go_up", "go_down")],
        name="key-door",
    )


def main() -> int:
    import tsc

    world = key_door_world()
    options = world.discover(seed=0)
    print(f"discovered {len(options)} options:")
    for o in options:
        print(f"  ({o['primitive']}, {o['until'] or '{}'})  found {o['found']} times")
    experience = world.explore(options, seed=0, episodes=20, options_per_episode=200)
    print(f"explored: {len(experience)} option runs in {experience.episodes} episodes")
    compiled = tsc.compile(experience)
    print(
        f"compiled: {len(compiled.symbols)} symbols, {len(compiled.operators)} operators"
    )
    result = compiled.plan(seed=0, rollouts=20)
    print(f"plan ({len(result['plan'])} options): {' '.join(result['plan'])}")
    print(
        f"model goal probability {result['model_goal_probability']:.3f}; "
        f"{round(result['world_success_rate'] * result['rollouts'])} of "
        f"{result['rollouts']} rollouts in the environment reached the treasure"
    )
    return 0 if result["world_success_rate"] > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
