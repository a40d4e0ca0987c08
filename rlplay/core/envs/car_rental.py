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
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

MAX_CARS, MAX_MOVE, RENT, MOVE_COST = 20, 5, 10.0, 2.0
SIZE, N_ACTIONS = MAX_CARS + 1, 2 * MAX_MOVE + 1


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


class Outcomes(Mapping):
    """``P[s][a] = [(p, s', r, terminated), ...]`` over arrays of every outcome: a state's lists are
    made when first asked for, and the planners take the arrays whole (``outcome_arrays``)."""

    def __init__(self, sa: np.ndarray, p: np.ndarray, s2: np.ndarray, r: np.ndarray) -> None:
        self.arrays = (sa, p, s2, r, np.zeros(len(p)))
        self.start = np.searchsorted(sa, np.arange(SIZE * SIZE * N_ACTIONS + 1))  # (s, a)'s outcomes: [start[k], start[k + 1])
        self._states: dict[int, dict[int, list]] = {}

    def outcome_arrays(self) -> tuple[np.ndarray, ...]:
        """(s·|A| + a, p, s', r, terminated) per outcome, by state, action, then next state."""
        return self.arrays

    def __len__(self) -> int:
        return SIZE * SIZE

    def __iter__(self):
        return iter(range(SIZE * SIZE))

    def __getitem__(self, s: int) -> dict[int, list]:
        if s not in self._states:
            if not 0 <= s < SIZE * SIZE:
                raise KeyError(s)
            _, p, s2, r, _ = self.arrays
            spans = [(self.start[s * N_ACTIONS + a], self.start[s * N_ACTIONS + a + 1]) for a in range(N_ACTIONS)]
            self._states[s] = {a: list(zip(p[i:j].tolist(), s2[i:j].tolist(), r[i:j].tolist(), [False] * (j - i)))
                               for a, (i, j) in enumerate(spans)}
        return self._states[s]


@functools.lru_cache(maxsize=2)
def model(requests: tuple[float, float], returns: tuple[float, float]) -> Outcomes:
    """Every (state, action) at once: the two places' days are independent, so p is an outer product."""
    (prob1, rented1), (prob2, rented2) = day(requests[0], returns[0]), day(requests[1], returns[1])
    n1, n2 = np.divmod(np.arange(SIZE * SIZE), SIZE)
    move = np.maximum(-n2[:, None], np.minimum(np.arange(N_ACTIONS)[None, :] - MAX_MOVE, n1[:, None]))  # [s, a]
    c1, c2 = np.minimum(n1[:, None] - move, MAX_CARS), np.minimum(n2[:, None] + move, MAX_CARS)
    p = prob1[c1][:, :, :, None] * prob2[c2][:, :, None, :]  # [s, a, cars at night at the first, at the second]
    r = RENT * (rented1[c1][:, :, :, None] + rented2[c2][:, :, None, :]) - MOVE_COST * np.abs(move)[:, :, None, None]
    p, r = p.reshape(SIZE * SIZE * N_ACTIONS, SIZE * SIZE), r.reshape(SIZE * SIZE * N_ACTIONS, SIZE * SIZE)
    sa, s2 = np.nonzero(p > 0)
    return Outcomes(sa, p[sa, s2], s2, r[sa, s2])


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
    def P(self) -> Outcomes:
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
