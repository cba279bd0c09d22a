"""Steps per second of a tsc world as a Gymnasium environment, beside Gymnasium's CartPole-v1
(a plain Python environment), in one run:

    python python/examples/steps_per_second.py [WORLD] [--seconds S]

Prints, per way of stepping, the steps taken and the steps per second: `env.step` one call a
step (random available primitives, from the action mask), the same through
`gymnasium.make` (with its wrappers), `run_random` (the random policy run in Rust, one call
for many steps), `step_many` (actions given from Python, one call for many steps), and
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
    rows.append(("tsc WorldEnv.step, one call a step", *timed(a.seconds, per_call(env, rng))))

    genv = gymnasium.make("tsc/World-v0", path=a.world)
    genv.reset(seed=0)
    rows.append(("tsc via gymnasium.make, one call a step", *timed(a.seconds, per_call(genv, rng))))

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

    cp = gymnasium.make("CartPole-v1")
    cp.reset(seed=0)

    def cartpole(n=1000):
        for _ in range(n):
            _, _, term, trunc, _ = cp.step(int(rng.integers(2)))
            if term or trunc:
                cp.reset()
        return n

    rows.append(("CartPole-v1 via gymnasium.make, one call a step", *timed(a.seconds, cartpole)))

    print(f"world: {a.world}")
    for name, steps, secs in rows:
        print(f"{name:<48} {steps:>11,} steps in {secs:5.2f} s: {steps / secs:>12,.0f} steps/s")


if __name__ == "__main__":
    main()
