# %% [markdown]
# # The Treasure Game from Python, cell by cell
#
# A notebook in the percent format (`# %%` cells): open it in Jupyter (with jupytext), VS Code
# or PyCharm and run the cells one at a time, or run the whole file as a script:
#
#     python python/examples/notebook.py
#
# It walks the seed paper's pipeline on `examples/treasure.tw`: the world as a Gymnasium
# environment, the options an agent discovers, what exploration records (as a DataFrame),
# the PPDDL domain it compiles, and a plan run in the world.

# %%
import pathlib

import numpy as np

import tsc

ROOT = pathlib.Path(__file__).resolve().parents[2] if "__file__" in dir() else pathlib.Path.cwd()
WORLD = str(ROOT / "examples" / "treasure.tw")
world = tsc.World.load(WORLD)
world

# %% [markdown]
# ## The world as a Gymnasium environment
# Actions are the primitives; `info["action_mask"]` marks the available ones; the observation
# is the world's `observe` block, bounded by what the world can produce.

# %%
env = tsc.make_env(WORLD)
obs, info = env.reset(seed=0)
print(world.primitives)
print(dict(zip(world.observation_names, obs.round(3))))
print("available:", [p for p, m in zip(world.primitives, info["action_mask"]) if m])
print("bounds:", env.observation_space.low.min(), "to", env.observation_space.high.max())

# %% [markdown]
# A random policy over the available primitives, for a few hundred steps:

# %%
rng = np.random.default_rng(0)
for _ in range(300):
    action = rng.choice(np.flatnonzero(info["action_mask"]))
    obs, reward, terminated, truncated, info = env.step(action)
    if terminated:
        break
frame = env.unwrapped._sim.render_rgba()  # (height, width, RGBA bytes) as tsc render draws
print("frame:", frame[0], "x", frame[1])

# %% [markdown]
# ## Options, by curiosity (the paper's Algorithm 1)

# %%
options = tsc.discover(world, seed=0)
for o in options:
    print(f"({o['primitive']}, {o['until'] or '{}'})".ljust(28), "found", o["found"], "times")

# %% [markdown]
# ## Exploration, as a DataFrame
# The same columns as the `transitions.csv` that `tsc explore` writes.

# %%
experience = tsc.explore(world, options, seed=0)
try:
    frame = experience.to_pandas()
    summary = frame.groupby("option_name").agg(runs=("step", "size"), steps=("reward", "mean"))
    summary["steps"] = -summary["steps"]
    print(summary.round(1))
except ImportError:
    columns = experience.columns()
    print(len(experience), "runs;", len(columns), "columns (install pandas for a DataFrame)")

# %% [markdown]
# ## The compile: symbols and operators in PPDDL

# %%
model = tsc.compile(experience)
print(model)
print(model.domain[:600])

# %% [markdown]
# ## A plan, run in the world
# The bundled planner's policy; each action runs its option in the simulator, replanning
# where the world surprises the model.

# %%
result = model.plan(seed=0, rollouts=20)
print(len(result["plan"]), "options:", " ".join(result["plan"][:6]), "...")
print(
    f"model goal probability {result['model_goal_probability']:.3f}; "
    f"world success {result['world_success_rate']:.2f} over {result['rollouts']} rollouts"
)
