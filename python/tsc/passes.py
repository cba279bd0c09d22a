"""The compiler's passes on a world: a ``.tw`` file, a :class:`tsc.World`, a
:class:`tsc.GymWorld`, or a user's own ``gymnasium.Env`` (wrapped in a ``GymWorld`` with
``goal=`` and the other keywords of :class:`tsc.GymWorld`).

    >>> import tsc
    >>> exp = tsc.explore("examples/treasure.tw", seed=0)     # as `tsc explore`
    >>> exp.to_pandas().groupby("option_name").size()          # the experience as a DataFrame
    >>> model = tsc.compile(exp)                               # as `tsc compile --from-experience`
    >>> model.plan(rollouts=20)["world_success_rate"]
"""

from __future__ import annotations

import os
from typing import Any, Callable, Optional

import gymnasium as gym

from . import _tsc
from ._tsc import Compiled, Experience, GymWorld, World

_GYM_KEYWORDS = ("primitives", "variables", "once", "reverse", "mask_key", "name")


def _world(world, goal: Optional[Callable[[Any], bool]] = None, **gym_keywords):
    """A world object for ``world``: a ``World`` or ``GymWorld`` as given, a ``gymnasium.Env``
    wrapped (``goal`` required), a path loaded."""
    unknown = set(gym_keywords) - set(_GYM_KEYWORDS)
    if unknown:
        raise TypeError(f"unexpected keyword arguments: {', '.join(sorted(unknown))}")
    if isinstance(world, (World, GymWorld)):
        if goal is not None or gym_keywords:
            raise TypeError("goal= and the GymWorld keywords go with a gymnasium.Env")
        return world
    if isinstance(world, gym.Env):
        if goal is None:
            raise TypeError(
                "a gymnasium.Env needs goal=: a callable on an observation that says whether "
                "the goal holds"
            )
        return GymWorld(world, goal, **gym_keywords)
    if goal is not None or gym_keywords:
        raise TypeError("goal= and the GymWorld keywords go with a gymnasium.Env")
    return World.load(os.fspath(world))


def discover(world, seed: int = 0, goal=None, **keywords):
    """Option discovery (the seed paper's Algorithm 1), as ``tsc discover``: a list of dicts
    (``primitive``, ``until``, ``found``, ``first_step``). On a ``GymWorld`` (or an Env),
    ``episodes``, ``steps`` and ``step_cap`` set the budget."""
    budget = {k: keywords.pop(k) for k in ("episodes", "steps", "step_cap") if k in keywords}
    w = _world(world, goal, **keywords)
    if isinstance(w, World):
        if budget:
            raise TypeError("a .tw world's discovery runs at tsc discover's budget")
        return w.discover(seed)
    return w.discover(seed, **budget)


def explore(
    world,
    options=None,
    seed: int = 0,
    episodes: int = 40,
    options_per_episode: int = 1000,
    batches: int = 4,
    goal=None,
    **gym_keywords,
) -> Experience:
    """Exploration, as ``tsc explore`` runs it: an :class:`tsc.Experience` (``.to_pandas()``,
    ``.to_arrow()``, ``.save(dir)``). ``options``: labels or discovery's dicts (default:
    discovery's). A Python environment is explored uniformly (novelty-seeking exploration
    returns to recorded states, which it cannot)."""
    w = _world(world, goal, **gym_keywords)
    return w.explore(
        options,
        seed=seed,
        episodes=episodes,
        options_per_episode=options_per_episode,
        batches=batches,
    )


def compile(source, seed: Optional[int] = None, world=None, goal=None, **gym_keywords) -> Compiled:
    """The compile, as ``tsc compile``: of a world (path, ``World``, ``GymWorld``, Env), or of
    an :class:`tsc.Experience` (in ``world`` when given, else the world it was gathered in;
    the seed defaults to the experience's). A :class:`tsc.Compiled`, which reads as a mapping
    too (``c["domain"]``)."""
    if isinstance(source, Experience):
        w = None if world is None else _world(world, goal, **gym_keywords)
        return _tsc.compile(source, seed=seed, world=w)
    if world is not None:
        raise TypeError("world= goes with an experience")
    w = _world(source, goal, **gym_keywords)
    return _tsc.compile(w, seed=seed)


def plan(source, seed: int = 0, **keywords) -> dict:
    """``tsc plan WORLD --format json`` as a dict for a world file (keywords ``rollouts``,
    ``refine``, ``time_limit``, ``max_options``); for a :class:`tsc.Compiled`, its
    ``plan(seed, rollouts, time_limit, max_options)`` (no refinement)."""
    if isinstance(source, Compiled):
        return source.plan(seed=seed, **keywords)
    return _tsc.plan(os.fspath(source), seed=seed, **keywords)
