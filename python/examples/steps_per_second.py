"""Steps per second of a tsc world as a Gymnasium environment, beside Gymnasium's CartPole-v1
(a plain Python environment), in one run:

    python python/examples/steps_per_second.py [WORLD] [--seconds S]

Prints, per way of stepping, the steps taken and the steps per second: `env.step` one call a
step with a policy drawing a random available primitive from the action mask (what the
policy costs included), the same through `gymnasium.make` (with its wrappers), `env.step`
with random actions drawn beforehand (the environment's own cost), `run_random` (the random policy run in Rust, one call
for many steps), `step_many` (actions given from Python, one call for many steps), an
environment that does nothing in the same loop (the ceiling of one call a step), and
CartPole-v1's `env.step` with random actions.
"""

from __future__ import annotations

import argparse
import pathlib
import time

import gymnasium
import numpy as np

import tsc

ROOT = pathlib.Path(__file__).resolve().parents[2]


def timed(seconds: float, step_batch) -> tuple[int, float]:
    """Calls `step_batch()` (which returns the steps it took) until `seconds` have passed."""
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        steps += step_batch()
    return steps, time.perf_counter() - t0


class Nothing(gymnasium.Env):
    """A Gymnasium environment whose step does nothing: the cost of the interface alone."""

    def __init__(self, k: int, n: int):
        self.observation_space = gymnasium.spaces.Box(-1, 1, (k,), np.float32)
        self.action_space = gymnasium.spaces.Discrete(n)
        self._obs = np.zeros(k, np.float32)
        self._mask_v = np.ones(n, np.int8)
        self._info = {"action_mask": self._mask_v}

    def _mask(self):
        return self._mask_v

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self._obs, self._info

    def step(self, action):
        return self._obs, 0.0, False, False, self._info


def given(env, rng, n=1000):
    """Steps `env` with actions drawn beforehand, uniform over its action space: what the
    environment costs a call, with next to nothing for the loop."""
    actions = rng.integers(0, env.action_space.n, size=n).tolist()

    def batch():
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        return n

    return batch


def per_call(env, rng, n=1000):
    def batch():
        done = 0
        mask = env._mask() if hasattr(env, "_mask") else env.unwrapped._mask()
        for _ in range(n):
            avail = np.flatnonzero(mask)
            a = int(rng.choice(avail)) if len(avail) else 0
            _, _, term, trunc, info = env.step(a)
            mask = info["action_mask"]
            done += 1
            if term or trunc:
                env.reset(seed=int(rng.integers(1 << 31)))
                mask = env.unwrapped._mask()
        return done

    return batch


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("world", nargs="?", default=str(ROOT / "examples" / "treasure.tw"))
    ap.add_argument("--seconds", type=float, default=3.0)
    a = ap.parse_args()
    rng = np.random.default_rng(0)
    rows = []

    env = tsc.make_env(a.world, seed=0)
    rows.append(("tsc WorldEnv.step + mask policy, one call a step", *timed(a.seconds, per_call(env, rng))))

    genv = gymnasium.make("tsc/World-v0", path=a.world)
    genv.reset(seed=0)
    rows.append(("tsc gymnasium.make + mask policy, one call a step", *timed(a.seconds, per_call(genv, rng))))

    # The environment's own cost: actions drawn beforehand (uniform over the primitives, as
    # CartPole's below), so that the loop costs next to nothing.
    env.reset(seed=0)
    rows.append(("tsc WorldEnv.step, random actions, one call a step", *timed(a.seconds, given(env, rng))))
    rows.append(("tsc gymnasium.make, random actions, one call a step", *timed(a.seconds, given(genv, rng))))

    env.reset(seed=0)

    def batched():
        steps, goal = env.run_random(100_000)
        if goal or steps < 100_000:
            env.reset(seed=int(rng.integers(1 << 31)))
        return max(steps, 1)

    rows.append(("tsc run_random, 100,000 steps a call", *timed(a.seconds, batched)))

    env.reset(seed=0)
    acts = rng.integers(0, env.action_space.n, size=100_000)

    def many():
        obs, term, _ = env.step_many(acts)
        if len(obs) < len(acts) or term[-1]:
            env.reset(seed=int(rng.integers(1 << 31)))
        return len(obs)

    rows.append(("tsc step_many, 100,000 given actions a call", *timed(a.seconds, many)))

    # The ceiling of one call a step: an environment that does nothing (a constant
    # observation and mask), in the loop WorldEnv.step is measured with.
    nothing = Nothing(env.observation_space.shape[0], env.action_space.n)
    nothing.reset(seed=0)
    rows.append(("a do-nothing Env + mask policy, one call a step", *timed(a.seconds, per_call(nothing, rng))))
    rows.append(("a do-nothing Env, random actions, one call a step", *timed(a.seconds, given(nothing, rng))))

    cp = gymnasium.make("CartPole-v1")
    cp.reset(seed=0)

    rows.append(("CartPole-v1 gymnasium.make, random actions, one call a step", *timed(a.seconds, given(cp, rng))))

    print(f"world: {a.world}")
    for name, steps, secs in rows:
        print(f"{name:<60} {steps:>11,} steps in {secs:5.2f} s: {steps / secs:>12,.0f} steps/s")


if __name__ == "__main__":
    main()
