"""The Python package against the command line: the same worlds, the same numbers."""

from __future__ import annotations

import json
import os
import pathlib
import re
import subprocess
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import tsc

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.tw"))


def tsc_bin() -> str:
    """The `tsc` binary of this checkout: $TSC_BIN (as `cargo test` sets it), else the
    release build."""
    b = os.environ.get("TSC_BIN") or str(ROOT / "target" / "release" / "tsc")
    if not pathlib.Path(b).exists():
        pytest.skip(f"no tsc binary at {b}: build it (cargo build --release) or set TSC_BIN")
    return b


def run(*args: str) -> str:
    p = subprocess.run([tsc_bin(), *args], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    return p.stdout


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_check_env_on_every_example(path):
    env = tsc.make_env(str(path))
    with warnings.catch_warnings():
        # The observe block declares no bounds: Gymnasium warns of the unbounded Box.
        warnings.simplefilter("ignore", UserWarning)
        check_env(env, skip_render_check=True)
    assert env.action_space.n == len(env.world.primitives)
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and obs.shape == env.observation_space.shape
    assert info["action_mask"].shape == (env.action_space.n,)


@pytest.mark.parametrize("name", ["treasure.tw", "lever.tw", "vault.tw"])
def test_random_episode_equals_tsc_simulate(name):
    world = str(ROOT / "examples" / name)
    seed, steps = 7, 300
    lines = [
        json.loads(l)
        for l in run("simulate", world, "--seed", str(seed), "--steps", str(steps),
                     "--format", "json").splitlines()
    ]
    env = tsc.make_env(world)
    prims = env.world.primitives
    obs, info = env.reset(seed=seed)
    names = env.world.observation_names
    first = lines[0]
    assert np.array_equal(obs, np.array([first["state"][n] for n in names], dtype=np.float32))
    assert info["goal"] == first["goal"]
    for line in lines[1:]:
        a = env.random_action()
        assert a is not None
        assert prims[a] == line["primitive"], f"step {line['step']}"
        obs, reward, terminated, truncated, info = env.step(a)
        want = np.array([line["state"][n] for n in names], dtype=np.float32)
        assert np.array_equal(obs, want), f"step {line['step']}: {obs} != {want}"
        assert terminated == line["goal"] and reward == (1.0 if line["goal"] else 0.0)
        assert info["ran"]
    assert len(lines) == steps + 1


def test_compile_is_byte_identical_to_tsc_compile(tmp_path):
    world = str(ROOT / "examples" / "lever.tw")
    out = tmp_path / "d.ppddl"
    run("compile", world, "--seed", "2", "-o", str(out), "--quiet")
    got = tsc.compile(world, seed=2)
    assert got["domain"] == out.read_text()
    assert got["problem"] == (tmp_path / "d.problem.ppddl").read_text()
    assert got["domain"].count("(:action") == len(got["operators"])
    assert len(got["options"]) > 0 and len(got["symbols"]) > 0
    assert got["transitions"] > 0


def test_a_broken_world_raises_its_diagnostics():
    with pytest.raises(tsc.DiagnosticError) as e:
        tsc.World.from_source("use platform\nmap {\n    cell 0\n}\n", "broken.tw")
    diags = e.value.diagnostics
    assert diags and all(d["file"] == "broken.tw" for d in diags)
    assert all(d["code"].startswith("E") and d["line"] >= 1 and d["column"] >= 1 for d in diags)
    assert "broken.tw:" in str(e.value) and diags[0]["code"] in str(e.value)
    with pytest.raises(tsc.DiagnosticError):
        tsc.World.load(str(ROOT / "tests" / "fixtures" / "tw" / "draw_bad.tw"))
    with pytest.raises(tsc.DiagnosticError):
        tsc.compile(str(ROOT / "tests" / "fixtures" / "tw" / "draw_bad.tw"))


def test_gymnasium_make_and_render():
    env = gymnasium.make("tsc/World-v0", path=str(ROOT / "examples" / "lever.tw"),
                         render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    # the agent is drawn in its green somewhere
    green = np.all(np.abs(img.astype(int) - [0x27, 0xAE, 0x60]) <= 2, axis=2)
    assert green.sum() > 50
    # an unavailable primitive is a wasted step: the state stays
    raw = env.unwrapped
    mask = raw._mask()
    if (mask == 0).any():
        a = int(np.flatnonzero(mask == 0)[0])
        before = raw._sim.full_state()
        _, _, _, _, info = env.step(a)
        assert not info["ran"] and raw._sim.full_state() == before


def test_random_runs_in_rust_reach_a_goal_and_are_deterministic():
    env = tsc.make_env(str(ROOT / "examples" / "lever.tw"))
    results = []
    for _ in range(2):
        env.reset(seed=11)
        results.append(env.run_random(200_000))
    assert results[0] == results[1]
    steps, goal = results[0]
    assert goal and 0 < steps < 200_000


def test_step_many_is_step_after_step():
    world = str(ROOT / "examples" / "treasure.tw")
    a = tsc.make_env(world)
    b = tsc.make_env(world)
    a.reset(seed=5)
    b.reset(seed=5)
    rng = np.random.default_rng(1)
    actions = rng.integers(0, a.action_space.n, size=2000).tolist()
    obs, term, ran = a.step_many(actions)
    assert obs.shape[1] == len(a.world.observation_names) and len(term) == len(ran) == len(obs)
    for i, act in enumerate(actions[: len(obs)]):
        o, r, t, _, info = b.step(act)
        assert np.array_equal(o, obs[i]) and t == term[i] and info["ran"] == ran[i], i
    assert ran.any() and not ran.all()
    assert np.array_equal(a.action_mask(), b.action_mask())
    with pytest.raises(IndexError):
        a.step_many([99])


def paper_plan():
    """The seed paper's 33-option plan, examples/plans/paper.options, as (p, t) pairs."""
    plan = []
    for line in (ROOT / "examples" / "plans" / "paper.options").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            p, t = (x.strip() for x in line.strip("()").split(","))
            plan.append((p, None if t == "{}" else t))
    return plan


def test_the_options_wrapper_runs_the_paper_plan_as_tsc_simulate_does():
    world = str(ROOT / "examples" / "treasure.tw")
    plan = paper_plan()
    assert len(plan) == 33
    distinct = sorted(set(plan), key=str)
    env = tsc.OptionsEnv(path=world, options=distinct)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        check_env(env, skip_render_check=True)
    reached = 0
    for seed in range(8):
        env.reset(seed=seed)
        goal, steps, broke = False, 0, False
        for o in plan:
            _, reward, goal, _, info = env.step(distinct.index(o))
            steps += info["primitive_steps"]
            if info["ended"] == "cannot-start":
                broke = True
                break
        p = subprocess.run(
            [tsc_bin(), "simulate", world, "--options",
             str(ROOT / "examples" / "plans" / "paper.options"), "--seed", str(seed)],
            capture_output=True, text=True, cwd=ROOT,
        )
        assert (p.returncode == 0) == goal, f"seed {seed}: {p.stdout}"
        assert f"ended after {steps} primitive steps" in p.stdout, f"seed {seed}: {p.stdout}"
        assert ("the run broke" in p.stdout) == broke
        reached += goal
    assert reached > 0


def test_discovered_options_are_tsc_discover_s():
    world = str(ROOT / "examples" / "treasure.tw")
    found = tsc.discover(world, seed=0)
    assert len(found) == 11  # the paper's 11 options on its map
    env = gymnasium.make("tsc/Options-v0", path=world)
    assert env.action_space.n == len(found)
    out = run("discover", world, "--seed", "0")
    for o in found:
        name = f"({o['primitive']}, {o['until'] or '{}'})"
        line = re.escape(name) + rf"\s+found\s+{o['found']}\s+first at step {o['first_step']}\b"
        assert re.search(line, out), f"{name}: {o}"


def test_plan_is_tsc_plan_s_json():
    world = str(ROOT / "examples" / "lever.tw")
    want = json.loads(run("plan", world, "--rollouts", "20", "--seed", "1", "--format", "json",
                          "--quiet"))
    got = tsc.plan(world, seed=1, rollouts=20)
    for d in (want, got):
        for k in ("compile_s", "plan_s", "rollouts_s"):
            d.pop(k)
        for r in d["refine"]:
            for k in [k for k in r if k.endswith("_s")]:
                r.pop(k)
    assert got == want
    assert got["world_success_rate"] > 0.9 and got["plan"]
    with pytest.raises(ValueError):
        tsc.plan(world, time_limit=0)
