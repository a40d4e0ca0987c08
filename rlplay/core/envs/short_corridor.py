"""The short corridor with switched actions (Sutton & Barto, Example 13.1): −1 per step until the goal.

Three states and the goal to their right. Right moves right and left moves left, except in the
second state, where they are switched; left in the first state stays put. Every state looks the
same (one observation, 0), so a policy can only choose how often to go right, p, in all of them:
any deterministic policy never reaches the goal, and the best is stochastic, p = 2 − √2 ≈ 0.59.
The value of every p is exact (:func:`policy_value`), and so is the optimum (:func:`optimal_p`).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

LEFT, RIGHT = 0, 1
GOAL = 3


def moves(state: int, action: int) -> int:
    """The next state; in state 1 the actions are switched."""
    step = 1 if action == RIGHT else -1
    if state == 1:
        step = -step
    return max(0, state + step)


class ShortCorridor(gym.Env):
    action_names = ("left", "right")

    def __init__(self) -> None:
        self.observation_space = gym.spaces.Discrete(1)  # aliased: the agent never knows where it is
        self.action_space = gym.spaces.Discrete(2)
        self.position = 0

    def reset(self, *, seed: int | None = None, options: Any = None):
        super().reset(seed=seed)
        self.position = 0
        return 0, {}

    def step(self, action: int):
        self.position = moves(self.position, int(action))
        return 0, -1.0, self.position == GOAL, False, {"position": self.position}


def policy_value(p: float) -> float:
    """v(start) when every state goes right with chance p: the Bellman equations, solved exactly."""
    if not 0.0 < p < 1.0:
        return -np.inf  # one of the states is never left
    a, b = np.eye(GOAL), np.full(GOAL, -1.0)
    for s in range(GOAL):
        for action, chance in ((RIGHT, p), (LEFT, 1.0 - p)):
            s2 = moves(s, action)
            if s2 != GOAL:
                a[s, s2] -= chance
    return float(np.linalg.solve(a, b)[0])


def optimal_p(tol: float = 1e-12) -> float:
    """The best chance of going right, by golden-section search of :func:`policy_value` (unimodal on (0, 1))."""
    lo, hi, g = 1e-9, 1.0 - 1e-9, (np.sqrt(5.0) - 1.0) / 2.0
    while hi - lo > tol:
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        if policy_value(m1) < policy_value(m2):
            lo = m1
        else:
            hi = m2
    return (lo + hi) / 2.0
