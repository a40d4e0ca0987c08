"""Jack's car rental (Sutton & Barto, Example 4.2, Figure 4.2).

Two locations with 0 … 20 cars each; the state is (cars at the first, cars at the second),
numbered first × 21 + second. Each night Jack moves m cars, −5 … 5 (positive: first to second)
at $2 a car; the next day requests and returns at each place are Poisson (3 and 4 requests, 3
and 2 returns on average); every car rented earns $10; cars over 20 go back to the company.
γ = 0.9 makes it a continuing task, cut into episodes by the scene's step limit.

Action a moves a − 5 cars; a move larger than the cars there moves all there are (so it ties
with that move). ``initial_policy`` is the book's π0, moving nothing. The model ``P`` is exact:
a day's requests beyond the cars there rent all of them, returns beyond 20 are lost, so no
Poisson tail is cut off; outcomes are merged per next state, with the expected reward of each.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

MAX_CARS, MAX_MOVE, RENT, MOVE_COST = 20, 5, 10.0, 2.0
SIZE = MAX_CARS + 1


def poisson(lam: float, n: int) -> np.ndarray:
    """P(X = k) for k < n, and P(X ≥ n) last: n + 1 numbers that sum to 1."""
    head = np.array([math.exp(-lam) * lam ** k / math.factorial(k) for k in range(n)])
    return np.append(head, max(0.0, 1.0 - head.sum()))


@functools.lru_cache(maxsize=4)
def day(requests: float, returns: float) -> tuple[np.ndarray, np.ndarray]:
    """For c cars in the morning: prob[c, e] of e cars at night, and rented[c, e], the expected rentals given e."""
    prob, rented = np.zeros((SIZE, SIZE)), np.zeros((SIZE, SIZE))
    for c in range(SIZE):
        asked = poisson(requests, c)  # k < c rentals, or all c
        for k, pk in enumerate(asked):
            back = poisson(returns, MAX_CARS - (c - k))  # the night's count is capped at 20
            for j, pj in enumerate(back):
                e = c - k + j
                prob[c, e] += pk * pj
                rented[c, e] += pk * pj * k
    np.divide(rented, prob, out=rented, where=prob > 0)
    return prob, rented


@functools.lru_cache(maxsize=2)
def model(requests: tuple[float, float], returns: tuple[float, float]) -> dict:
    first, second = day(requests[0], returns[0]), day(requests[1], returns[1])
    P: dict[int, dict[int, list]] = {}
    for n1 in range(SIZE):
        for n2 in range(SIZE):
            s = n1 * SIZE + n2
            P[s] = {}
            for a in range(2 * MAX_MOVE + 1):
                move = max(-n2, min(a - MAX_MOVE, n1))
                c1, c2 = min(n1 - move, MAX_CARS), min(n2 + move, MAX_CARS)
                p = np.outer(first[0][c1], second[0][c2])
                r = RENT * (first[1][c1][:, None] + second[1][c2][None, :]) - MOVE_COST * abs(move)
                e1, e2 = np.nonzero(p > 0)
                P[s][a] = list(zip(p[e1, e2].tolist(), (e1 * SIZE + e2).tolist(), r[e1, e2].tolist(), [False] * len(e1)))
    return P


class CarRental(gym.Env):
    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, start: tuple[int, int] = (10, 10), render_mode: str | None = None) -> None:
        self.requests, self.returns = (3.0, 4.0), (3.0, 2.0)
        self.observation_space = spaces.Discrete(SIZE * SIZE)
        self.action_space = spaces.Discrete(2 * MAX_MOVE + 1)
        self.start_state = int(start[0]) * SIZE + int(start[1])
        self.render_mode = render_mode
        self.s = self.start_state
        self.initial_policy = np.full(SIZE * SIZE, MAX_MOVE)  # π0: move nothing

    @property
    def P(self) -> dict:
        return model(self.requests, self.returns)  # built once per process, on first use

    @property
    def action_names(self) -> tuple[str, ...]:
        return tuple(f"move {a - MAX_MOVE:+d}" for a in range(2 * MAX_MOVE + 1))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.s = self.start_state
        return self.s, {}

    def step(self, action):
        n1, n2 = divmod(self.s, SIZE)
        move = max(-n2, min(int(action) - MAX_MOVE, n1))
        c1, c2 = min(n1 - move, MAX_CARS), min(n2 + move, MAX_CARS)
        rng, reward = self.np_random, -MOVE_COST * abs(move)
        after = []
        for cars, lam_out, lam_in in ((c1, self.requests[0], self.returns[0]), (c2, self.requests[1], self.returns[1])):
            rented = min(cars, int(rng.poisson(lam_out)))
            reward += RENT * rented
            after.append(min(MAX_CARS, cars - rented + int(rng.poisson(lam_in))))
        self.s = after[0] * SIZE + after[1]
        return self.s, reward, False, False, {}

    def render(self) -> str | None:
        return self.ansi() if self.render_mode == "ansi" else None

    def ansi(self) -> str:
        n1, n2 = divmod(self.s, SIZE)
        return f"first location {n1:2} cars {'▮' * n1}\nsecond location {n2:2} cars {'▮' * n2}\n"
