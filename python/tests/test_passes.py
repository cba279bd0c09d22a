"""The passes from Python: exploration as `tsc explore` writes it, compiles from experience,
a Python-written Gymnasium environment through the whole pipeline, and the sweep example
against `tsc sweep`."""

from __future__ import annotations

import importlib.util
import json
import pathlib
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import tsc

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "python" / "examples"
sys.path.insert(0, str(EXAMPLES))

from key_door_env import PRIMITIVES, VARIABLES, KeyDoorEnv, at_treasure  # noqa: E402
from key_door_env import key_door_world as key_door  # noqa: E402
from test_tsc import run  # noqa: E402


# -- a .tw world: the experience contract ---------------------------------------------------


def test_explore_saves_what_tsc_explore_writes_and_compiles_as_tsc_compile(tmp_path):
    world = str(ROOT / "examples" / "lever.tw")
    exp = tsc.explore(world, seed=3)
    exp.save(str(tmp_path / "py"))
    run("explore", world, "--seed", "3", "-o", str(tmp_path / "cli"))
    for table in ("transitions.csv", "initiation.csv", "starts.csv"):
        a = (tmp_path / "py" / table).read_bytes()
        b = (tmp_path / "cli" / table).read_bytes()
        assert a == b, table
    # What Python wrote, compiled by the command line, is the world's own compile.
    run("compile", world, "--seed", "3", "--quiet", "-o", str(tmp_path / "direct.ppddl"))
    run(
        "compile", world, "--seed", "3", "--quiet",
        "--from-experience", str(tmp_path / "py"), "-o", str(tmp_path / "from.ppddl"),
    )
    direct = (tmp_path / "direct.ppddl").read_text()
    assert (tmp_path / "from.ppddl").read_text() == direct
    # And compiled in Python, from the experience object and from the directory read back.
    assert tsc.compile(exp)["domain"] == direct
    back = tsc.Experience.load(str(tmp_path / "cli"))
    assert len(back) == len(exp) and back.variables == exp.variables
    with pytest.raises(ValueError, match="compiles in a world"):
        tsc.compile(back)
    assert tsc.compile(back, world=world).domain == direct


def test_the_experience_as_data_frames_is_the_csv_tables(tmp_path):
    pd = pytest.importorskip("pandas", reason="pandas is a test dependency")
    world = str(ROOT / "examples" / "lever.tw")
    exp = tsc.explore(world, seed=1, episodes=5, options_per_episode=100)
    exp.save(str(tmp_path))
    for table in ("transitions", "initiation", "starts"):
        df = exp.to_pandas(table)
        csv = pd.read_csv(tmp_path / f"{table}.csv")
        assert list(df.columns) == list(csv.columns), table
        assert len(df) == len(csv)
        for c in df.columns:
            if df[c].dtype == object:
                assert list(df[c]) == list(csv[c]), (table, c)
            else:
                assert np.array_equal(df[c].to_numpy(), csv[c].to_numpy()), (table, c)
    pa = pytest.importorskip("pyarrow", reason="pyarrow is a test dependency")
    t = exp.to_arrow()
    assert isinstance(t, pa.Table) and t.num_rows == len(exp)
    with pytest.raises(ValueError, match="one of"):
        exp.columns("nope")


def test_a_broken_experience_directory_raises_its_diagnostic(tmp_path):
    world = str(ROOT / "examples" / "lever.tw")
    tsc.explore(world, seed=0, episodes=2, options_per_episode=5).save(str(tmp_path))
    path = tmp_path / "transitions.csv"
    lines = path.read_text().splitlines()
    lines[2] = lines[2].replace(",", ",x", 1)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(tsc.DiagnosticError) as e:
        tsc.Experience.load(str(tmp_path))
    d = e.value.diagnostics[0]
    assert d["file"].endswith("transitions.csv") and d["line"] == 3, d


# -- a Gymnasium environment written in Python -----------------------------------------------


def test_a_python_environment_goes_through_the_whole_pipeline(tmp_path):
    env = KeyDoorEnv()
    world = key_door(env)
    options = tsc.discover(world, seed=0)
    labels = {(o["primitive"], o["until"]) for o in options}
    # The options a designer would name: walk to the ladder, climb, walk to the key, take it.
    for want in [("go_right", "go_up"), ("go_up", None), ("go_right", "interact"), ("interact", None)]:
        assert want in labels, (want, labels)
    exp = tsc.explore(world, options, seed=0, episodes=20, options_per_episode=200)
    assert exp.variables == VARIABLES and len(exp) > 0
    assert exp.to_pandas()["goal"].sum() > 0, "exploration reached the treasure"
    model = tsc.compile(exp)
    assert "(define (domain" in model.domain and model.operators
    # Written to disk in tsc explore's format, read back, compiled in the environment: the
    # same domain.
    exp.save(str(tmp_path / "exp"))
    back = tsc.Experience.load(str(tmp_path / "exp"))
    assert tsc.compile(back, world=key_door()).domain == model.domain
    before = env.goals_reached
    result = model.plan(seed=0, rollouts=20)
    # The rollouts ran in this environment: it saw the treasure reached once per success.
    successes = round(result["world_success_rate"] * result["rollouts"])
    assert env.goals_reached - before == successes
    assert result["world_success_rate"] == 1.0, result
    assert result["model_goal_probability"] >= 0.95, result
    # The plan fetches the key and opens the door: two interactions.
    assert sum(a.startswith("interact") for a in result["plan"]) == 2, result["plan"]


def test_a_python_environment_compiles_the_same_for_the_same_seed():
    a = tsc.compile(key_door(), seed=4)
    b = tsc.compile(key_door(), seed=4)
    assert a.domain == b.domain and a.problem == b.problem
    # A plain gymnasium.Env with goal= is wrapped the same way.
    c = tsc.compile(
        KeyDoorEnv(), seed=4, goal=at_treasure, primitives=PRIMITIVES, variables=VARIABLES,
        once=["interact"], reverse=[("go_left", "go_right"), ("go_up", "go_down")],
        name="key-door",
    )
    assert c.domain == a.domain


class NoMask(KeyDoorEnv):
    def reset(self, *, seed=None, options=None):
        obs, _ = super().reset(seed=seed)
        return obs, {}


class Breaks(KeyDoorEnv):
    def step(self, action):
        if action == 4:
            raise RuntimeError("the interact handler broke")
        return super().step(action)


def test_a_python_environment_that_breaks_the_contract_says_what():
    with pytest.raises(ValueError, match="action_mask"):
        tsc.GymWorld(NoMask(), goal=at_treasure)
    with pytest.raises(ValueError, match="3 names for 5 actions"):
        tsc.GymWorld(KeyDoorEnv(), goal=at_treasure, primitives=["a", "b", "c"])
    with pytest.raises(ValueError, match="goal"):
        tsc.GymWorld(KeyDoorEnv(), goal=3)
    with pytest.raises(TypeError, match="goal="):
        tsc.discover(KeyDoorEnv())
    with pytest.raises(ValueError, match="not Discrete"):
        env = KeyDoorEnv()
        env.action_space = gym.spaces.Box(0, 1, (2,))
        tsc.GymWorld(env, goal=at_treasure)
    # An exception in the environment surfaces as itself, not as a wrong model.
    with pytest.raises(RuntimeError, match="interact handler broke"):
        tsc.discover(tsc.GymWorld(Breaks(), goal=at_treasure), seed=0)


# -- sweeps from Python --------------------------------------------------------------------


def sweep_module():
    spec = importlib.util.spec_from_file_location("sweep_example", EXAMPLES / "sweep.py")
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


SWEEP_WORLDS = ["examples/lever.tw", "examples/gate.tw"]
SWEEP_SEEDS = [0, 1]


def tsc_sweep_rows() -> dict:
    out = run(
        "sweep", *SWEEP_WORLDS, "--seeds", "0-1", "--rollouts", "10", "--jobs", "2",
        "--format", "json",
    )
    return {(r["world"], r["seed"]): r for r in json.loads(out)["rows"]}


def same_rows(rows, expected):
    assert len(rows) == len(expected)
    for r in rows:
        e = expected[(r["world"], r["seed"])]
        assert r["world_success_rate"] == e["world_success_rate"], (r, e)
        assert r["model_goal_probability"] == e["model_goal_probability"], (r, e)
        assert r["plan_length"] == e["plan_length"], (r, e)


def test_the_futures_sweep_gives_tsc_sweep_s_rows(monkeypatch):
    monkeypatch.chdir(ROOT)
    rows = sweep_module().sweep_futures(SWEEP_WORLDS, SWEEP_SEEDS, rollouts=10, workers=2)
    same_rows(rows, tsc_sweep_rows())


def test_the_ray_sweep_gives_tsc_sweep_s_rows(monkeypatch):
    pytest.importorskip("ray", reason="Ray is not installed here (pip install ray)")
    monkeypatch.chdir(ROOT)
    rows = sweep_module().sweep_ray(SWEEP_WORLDS, SWEEP_SEEDS, rollouts=10, workers=2)
    same_rows(rows, tsc_sweep_rows())


def test_the_sweep_example_runs_as_a_script():
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / "sweep.py"), "examples/lever.tw", "--seeds", "0",
         "--rollouts", "5", "--workers", "1"],
        capture_output=True, text=True, cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr
    assert "1 of 1 seeds at 0.95 or more" in p.stdout, p.stdout


def test_the_key_door_example_runs_as_a_script():
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / "key_door_env.py")], capture_output=True, text=True,
    )
    assert p.returncode == 0, p.stderr
    assert "20 of 20 rollouts in the environment reached the treasure" in p.stdout, p.stdout


def test_the_notebook_example_runs_as_a_script():
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / "notebook.py")], capture_output=True, text=True,
    )
    assert p.returncode == 0, p.stderr
    assert "world success 1.00 over 20 rollouts" in p.stdout, p.stdout


def test_the_observation_space_is_bounded_by_the_world():
    env = tsc.make_env(str(ROOT / "examples" / "treasure.tw"))
    space = env.observation_space
    # Positions as shares of the map, angles, bits: all finite, and the positions within 0..1.
    assert np.isfinite(space.low).all() and np.isfinite(space.high).all()
    names = env.unwrapped.world.observation_names
    assert space.low[names.index("playerx")] == 0 and space.high[names.index("playerx")] == 1
    assert space.low[names.index("bolt_locked")] == 0 and space.high[names.index("bolt_locked")] == 1
    # Every observation of a long random run lies within them.
    obs, info = env.reset(seed=5)
    rng = np.random.default_rng(5)
    for _ in range(3000):
        assert space.contains(obs), obs
        obs, _, terminated, _, info = env.step(rng.choice(np.flatnonzero(info["action_mask"])))
        if terminated:
            obs, info = env.reset()


def test_symbols_and_operators_as_python_objects_are_the_domain_s():
    c = tsc.compile(str(ROOT / "examples" / "lever.tw"), seed=0)
    syms = c.symbol_table()
    assert [s["name"] for s in syms] == c.symbols
    for s in syms:
        assert s["variables"] and len(s["mean"]) == len(s["variables"])
        assert all(lo <= m <= hi for lo, m, hi in zip(s["min"], s["mean"], s["max"]))
    # The start's symbols are the problem's :init.
    init = c.problem[c.problem.index("(:init"):c.problem.index("(:goal")]
    for s in syms:
        assert (f"({s['name']})" in init) == s["start"], s["name"]
    ops = c.operator_table()
    assert [o["name"] for o in ops] == c.operators
    actions = c.domain.split("(:action ")[1:]
    by_name = {a.split()[0]: a for a in actions}
    for o in ops:
        text = by_name[o["name"]]
        pre = text[text.index(":precondition"):text.index(":effect")]
        for s in o["precondition"]:
            assert f"({s})" in pre, (o["name"], s)
        assert abs(sum(x["probability"] for x in o["outcomes"]) - 1) < 1e-9, o
        for x in o["outcomes"]:
            for s in x["add"]:
                assert f"({s})" in text[text.index(":effect"):], (o["name"], s)


@pytest.mark.parametrize("slip", [0.0, 0.2])
def test_a_plane_of_rooms_with_a_gate_reaches_its_target(slip):
    from rooms_env import PRIMITIVES as ROOM_PRIMITIVES
    from rooms_env import Rooms, at_target

    for seed in range(3):
        world = tsc.GymWorld(
            Rooms(slip), goal=at_target, primitives=ROOM_PRIMITIVES, variables=["x", "y", "gate"],
            once=["press"], reverse=[("north", "south"), ("east", "west")],
        )
        model = tsc.compile(world, seed=seed)
        result = model.plan(seed=seed, rollouts=50)
        assert result["world_success_rate"] >= 0.95, (slip, seed, result)
        assert any(a.startswith("press") for a in result["plan"]), result["plan"]
