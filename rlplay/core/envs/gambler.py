"""The Gambler's problem (Sutton & Barto, Example 4.3, Figure 4.3; Exercise 4.9's p_h 0.25 and 0.55).

The capital s runs from 1 to 99; a stake of 1 … min(s, 100 − s) is won with probability ``p_h``
(the capital grows by the stake) or lost. Reaching 100 pays +1 and ends the episode, reaching 0
ends it with nothing; γ = 1, so V(s) is the chance of winning from s. States are the capital
0 … 100 (0 and 100 terminal, absorbing); the episode starts at ``start`` (default 50).

Every state has the same 50 actions, stakes 1 … 50 (action a stakes a + 1): a stake larger than
the capital allows is the largest one allowed, so it ties with it and never beats it. Stake 0,
which the book's action set includes, is left out: with γ = 1 it is worth exactly V(s) at the
fixed point and so would tie with every optimal stake. ``legal_stakes(s)`` says which are real.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from gymnasium import spaces

GOAL = 100


class Gambler(gym.Env):
    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, p_h: float = 0.4, start: int = 50, render_mode: str | None = None) -> None:
        if not 0.0 < p_h < 1.0:
            raise ValueError(f"p_h: expected a probability in (0, 1), got {p_h}")
        if not 1 <= start < GOAL:
            raise ValueError(f"start: expected a capital from 1 to {GOAL - 1}, got {start}")
        self.p_h, self.start_state = float(p_h), int(start)
        self.observation_space = spaces.Discrete(GOAL + 1)
        self.action_space = spaces.Discrete(GOAL // 2)
        self.render_mode = render_mode
        self.P = {s: {a: self._outcomes(s, a) for a in range(GOAL // 2)} for s in range(GOAL + 1)}
        self.s = self.start_state

    @property
    def action_names(self) -> tuple[str, ...]:
        return tuple(f"stake {a + 1}" for a in range(GOAL // 2))

    @staticmethod
    def legal_stakes(s: int) -> range:
        return range(1, min(s, GOAL - s) + 1)

    def _outcomes(self, s: int, a: int) -> list[tuple[float, int, float, bool]]:
        if s in (0, GOAL):
            return [(1.0, s, 0.0, True)]
        stake = min(a + 1, s, GOAL - s)
        win, lose = s + stake, s - stake
        return [(self.p_h, win, 1.0 if win == GOAL else 0.0, win == GOAL), (1.0 - self.p_h, lose, 0.0, lose == 0)]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.s = self.start_state
        return self.s, {}

    def step(self, action):
        (p, win, r_win, d_win), (_, lose, _, d_lose) = self.P[self.s][int(action)]
        won = self.np_random.random() < p
        self.s = win if won else lose
        return self.s, (r_win if won else 0.0), (d_win if won else d_lose), False, {}

    def render(self) -> str | None:
        return self.ansi() if self.render_mode == "ansi" else None

    def ansi(self) -> str:
        width = 50
        filled = round(self.s / GOAL * width)
        return f"capital {self.s:3}  [{'█' * filled}{'·' * (width - filled)}] {GOAL}\n"
