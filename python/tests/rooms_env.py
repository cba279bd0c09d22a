"""Two rooms on a plane, a gate between them opened by a switch: a Gymnasium environment of
another shape than the platform worlds (four moves in the plane, no floors or ladders, an
optional slip that carries a move one cell further). Test material for tsc.GymWorld."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

MAP = [
    "#########",
    "#.S.#..T#",
    "#...G...#",
    "#...#...#",
    "#########",
]
NORTH, SOUTH, EAST, WEST, PRESS = range(5)
PRIMITIVES = ["north", "south", "east", "west", "press"]
MOVES = {NORTH: (0, -1), SOUTH: (0, 1), EAST: (1, 0), WEST: (-1, 0)}


class Rooms(gym.Env):
    def __init__(self, slip: float = 0.0):
        self.action_space = gym.spaces.Discrete(5)
        self.observation_space = gym.spaces.Box(0, 9, (3,), np.float32)
        self.slip = slip
        self.x, self.y, self.gate = 1, 3, 0

    def _free(self, x, y):
        c = MAP[y][x]
        return c != "#" and (c != "G" or self.gate)

    def _mask(self):
        m = np.zeros(5, np.int8)
        for a, (dx, dy) in MOVES.items():
            m[a] = self._free(self.x + dx, self.y + dy)
        m[PRESS] = MAP[self.y][self.x] == "S" and not self.gate
        return m

    def _obs(self):
        return np.array([self.x, self.y, self.gate], np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.y, self.gate = int(self.np_random.integers(1, 4)), 3, 0
        return self._obs(), {"action_mask": self._mask()}

    def step(self, action):
        if self._mask()[action]:
            if action == PRESS:
                self.gate = 1
            else:
                dx, dy = MOVES[action]
                self.x += dx
                self.y += dy
                if (
                    self.slip
                    and self.np_random.random() < self.slip
                    and self._free(self.x + dx, self.y + dy)
                ):
                    self.x += dx
                    self.y += dy
        done = MAP[self.y][self.x] == "T"
        return self._obs(), -1.0, done, False, {"action_mask": self._mask()}


def at_target(obs) -> bool:
    return MAP[int(obs[1])][int(obs[0])] == "T"
