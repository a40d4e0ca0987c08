"""Continuous observations binned into one discrete state, so tabular agents can try CartPole."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from rlplay.core.errors import SceneError
from rlplay.core.world.scenes import Scene

# Velocities of CartPole are unbounded; these ranges cover what a balancing pole sees.
KNOWN_BOUNDS = {
    "CartPole-v1": ((-2.4, -3.0, -0.21, -3.5), (2.4, 3.0, 0.21, 3.5), (3, 3, 8, 12)),
    "CartPole-v0": ((-2.4, -3.0, -0.21, -3.5), (2.4, 3.0, 0.21, 3.5), (3, 3, 8, 12)),
}


def default_bounds(scene: Scene) -> tuple[tuple[float, ...], tuple[float, ...]]:
    spec = scene.env
    known = KNOWN_BOUNDS.get(spec.id)
    low = spec.low or (known[0] if known else None)
    high = spec.high or (known[1] if known else None)
    if low is None or high is None:
        env = gym.make(spec.id, **dict(spec.kwargs))
        space = env.observation_space
        env.close()
        if not (np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))):
            raise SceneError(scene.source, "env.discretise", f"{spec.id} has unbounded observations; expected low and high lists")
        low, high = tuple(map(float, space.low)), tuple(map(float, space.high))
    return tuple(low), tuple(high)


def default_bins(scene: Scene, dims: int) -> tuple[int, ...]:
    known = KNOWN_BOUNDS.get(scene.env.id)
    return scene.env.bins or (known[2] if known else (6,) * dims)


class Discretise(gym.ObservationWrapper):
    """Maps a Box observation to one integer: the index of its cell in a grid of bins."""

    def __init__(self, env: gym.Env, bins: tuple[int, ...], low, high) -> None:
        super().__init__(env)
        dims = env.observation_space.shape[0]
        if not (len(bins) == len(low) == len(high) == dims):
            raise ValueError(f"discretise: expected {dims} bins, low and high values")
        self.bins = np.asarray(bins, dtype=np.int64)
        self.low = np.asarray(low, dtype=np.float64)
        self.width = (np.asarray(high, dtype=np.float64) - self.low) / self.bins
        self.strides = np.cumprod(np.concatenate(([1], self.bins[:0:-1])))[::-1]
        self.observation_space = gym.spaces.Discrete(int(np.prod(self.bins)))
        self.last_raw = None

    def observation(self, obs) -> int:
        self.last_raw = obs  # the unbinned observation, for views that draw the real state
        idx = np.floor((np.asarray(obs, dtype=np.float64) - self.low) / self.width).astype(np.int64)
        idx = np.clip(idx, 0, self.bins - 1)
        return int(idx @ self.strides)
