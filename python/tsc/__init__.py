"""tsc from Python: `.tw` worlds as Gymnasium environments, and the compiler's passes.

The work is done in Rust (the extension module ``tsc._tsc``); this package adds the
Gymnasium environment on top of it.

    >>> import tsc
    >>> env = tsc.make_env("examples/treasure.tw", seed=0)
    >>> obs, info = env.reset(seed=0)
    >>> info["action_mask"]            # the primitives available here
    >>> out = tsc.compile("examples/treasure.tw", seed=0)
    >>> out["domain"][:40]             # the PPDDL domain, as `tsc compile` writes it
    >>> exp = tsc.explore("examples/treasure.tw", seed=0)
    >>> exp.to_pandas()                # the experience as a DataFrame (tsc explore's columns)

A Gymnasium environment of your own goes through the same passes: ``tsc.GymWorld(env,
goal=...)`` (see ``python/examples/key_door_env.py``).
"""

from __future__ import annotations

from ._tsc import Compiled, DiagnosticError, Experience, GymWorld, Sim, World, version
from .env import OptionsEnv, WorldEnv, make_env
from .passes import compile, discover, explore, plan

__all__ = [
    "Compiled",
    "DiagnosticError",
    "Experience",
    "GymWorld",
    "OptionsEnv",
    "Sim",
    "World",
    "WorldEnv",
    "compile",
    "discover",
    "explore",
    "make_env",
    "plan",
    "version",
]

try:  # Gymnasium's registry: gymnasium.make("tsc/World-v0", path=...)
    import gymnasium as _gym

    if "tsc/World-v0" not in _gym.registry:
        _gym.register(id="tsc/World-v0", entry_point="tsc.env:WorldEnv")
    if "tsc/Options-v0" not in _gym.registry:
        _gym.register(id="tsc/Options-v0", entry_point="tsc.env:OptionsEnv")
except ImportError:  # pragma: no cover - gymnasium is a dependency
    pass
