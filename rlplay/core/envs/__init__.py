"""Environments: rlplay's GridWorld, gymnasium ids, and what tabular agents need: a discretiser for
continuous observations, one index for a Tuple of Discrete ones."""

from __future__ import annotations

import gymnasium as gym

from rlplay.core.envs.discrete_tuple import FlattenDiscreteTuple, is_discrete_tuple
from rlplay.core.envs.discretise import Discretise, default_bins, default_bounds
from rlplay.core.envs.gridworld import GridWorld
from rlplay.core.world.scenes import GridSpec, Scene
from rlplay.registration import BOOK_ENVS
from rlplay.registration import register as register_with

__all__ = ["GridWorld", "Discretise", "FlattenDiscreteTuple", "make_env", "register", "step_limit"]

def register() -> None:
    """Make ``gymnasium.make("rlplay/GridWorld-v0", scene=...)`` and the book's worlds work
    (``import rlplay`` sees to it once gymnasium is imported: rlplay/registration.py)."""
    register_with(gym)


def make_env(scene: Scene, *, discrete_obs: bool = False) -> gym.Env:
    """The scene's environment; ``discrete_obs`` wraps continuous observations in the discretiser
    and a Tuple of Discrete ones in one index.

    Grid worlds are built directly (no checker wrappers) so stepping them costs as little as possible.
    """
    if isinstance(scene.env, GridSpec):
        return GridWorld(scene)
    if scene.env.id in BOOK_ENVS:  # ours, checked by the tests: no checker wrappers on every step
        env = gym.make(scene.env.id, disable_env_checker=True, **dict(scene.env.kwargs)).unwrapped
        return gym.wrappers.TimeLimit(env, scene.max_steps) if scene.max_steps else env
    extra = {"max_episode_steps": scene.max_steps} if scene.max_steps else {}
    env = gym.make(scene.env.id, **dict(scene.env.kwargs), **extra)
    if discrete_obs and isinstance(env.observation_space, gym.spaces.Box):
        low, high = default_bounds(scene)
        env = Discretise(env, bins=default_bins(scene, len(low)), low=low, high=high)
    elif discrete_obs and is_discrete_tuple(env.observation_space):
        env = FlattenDiscreteTuple(env)
    return env


def step_limit(env: gym.Env) -> int | None:
    """The episode step limit an env enforces itself, if any."""
    limit = getattr(env.unwrapped, "max_steps", None)
    if limit:
        return int(limit)
    spec = getattr(env, "spec", None)
    return getattr(spec, "max_episode_steps", None) if spec is not None else None
