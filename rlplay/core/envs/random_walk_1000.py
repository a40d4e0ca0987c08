"""The 1000-state random walk (Sutton & Barto, Example 9.1): prediction with function approximation.

States 1…1000 (observations 0…999), start at 500. Each step jumps 1 to 100 states, left or right
with equal chance, all jumps equally likely; a jump past either end ends the episode with −1 on
the left, +1 on the right, 0 otherwise. One action ("walk"): the policy is the walk itself, so
what an agent learns is the value of that policy. The model is exact, so are the references:
the true values, the on-policy distribution μ, and the best any linear features can do.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import gymnasium as gym
import numpy as np

N_STATES, START, JUMP = 1000, 499, 100


class RandomWalk1000(gym.Env):
    action_names = ("walk",)

    def __init__(self) -> None:
        self.observation_space = gym.spaces.Discrete(N_STATES)
        self.action_space = gym.spaces.Discrete(1)
        self.state = START

    def reset(self, *, seed: int | None = None, options: Any = None):
        super().reset(seed=seed)
        self.state = START
        return self.state, {}

    def step(self, action: int):
        jump = int(self.np_random.integers(1, JUMP + 1)) * (1 if self.np_random.random() < 0.5 else -1)
        self.state += jump
        if self.state < 0:
            return 0, -1.0, True, False, {}
        if self.state >= N_STATES:
            return N_STATES - 1, 1.0, True, False, {}
        return self.state, 0.0, False, False, {}


@lru_cache(maxsize=1)
def model() -> tuple[np.ndarray, np.ndarray]:
    """(P, r): P[s, s'] the chance of moving s → s' without ending, r[s] the expected reward of a step."""
    p, r = np.zeros((N_STATES, N_STATES)), np.zeros(N_STATES)
    each = 1.0 / (2 * JUMP)
    for s in range(N_STATES):
        for jump in range(1, JUMP + 1):
            for s2 in (s - jump, s + jump):
                if 0 <= s2 < N_STATES:
                    p[s, s2] += each
                else:
                    r[s] += each * (-1.0 if s2 < 0 else 1.0)
    return p, r


@lru_cache(maxsize=1)
def true_values() -> np.ndarray:
    """v_π(s) = r + P v, solved exactly (γ = 1; every episode ends)."""
    p, r = model()
    return np.linalg.solve(np.eye(N_STATES) - p, r)


@lru_cache(maxsize=1)
def on_policy_distribution() -> np.ndarray:
    """μ(s): the fraction of time spent in s (expected visits per episode, normalised; section 9.2)."""
    p, _ = model()
    start = np.zeros(N_STATES)
    start[START] = 1.0
    visits = np.linalg.solve((np.eye(N_STATES) - p).T, start)
    return visits / visits.sum()


def rms_error(values: np.ndarray) -> float:
    """√VE: the μ-weighted root-mean-square error against the true values (the book's measure)."""
    return float(np.sqrt(on_policy_distribution() @ (np.asarray(values) - true_values()) ** 2))


def best_weights(features: np.ndarray) -> np.ndarray:
    """Where gradient Monte Carlo converges: the μ-weighted least-squares fit of the true values."""
    mu = on_policy_distribution()
    x = features * np.sqrt(mu)[:, None]
    return np.linalg.lstsq(x, true_values() * np.sqrt(mu), rcond=None)[0]


def td_fixed_point(features: np.ndarray) -> np.ndarray:
    """Where linear semi-gradient TD(0) converges (section 9.4): w = A⁻¹ b, A = Xᵀ D (X − P X), b = Xᵀ D r."""
    p, r = model()
    d = on_policy_distribution()[:, None] * features
    return np.linalg.lstsq(d.T @ (features - p @ features), d.T @ r, rcond=None)[0]
