"""Maximization bias (Sutton & Barto, Example 6.7, Figure 6.5).

The episode starts in A, which has two actions: right ends it with 0, left moves to B with 0.
B has ``n_b`` actions, each ending the episode with a reward drawn from N(−0.1, 1): left is worse
on average, but the maximum of B's noisy estimates looks good, so Q-learning goes left at first.
States: A = 0, B = 1, the end = 2. All states share one action space of ``n_b`` actions;
``legal_actions`` says A has only its first two (0 left, 1 right) and the tabular agents keep to them.
The model ``P`` carries B's mean reward, −0.1, which is all the values need.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from gymnasium import spaces

A, B, END = 0, 1, 2
LEFT, RIGHT = 0, 1


class MaxBias(gym.Env):
    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, n_b: int = 10, mean: float = -0.1, render_mode: str | None = None) -> None:
        if n_b < 2:
            raise ValueError(f"n_b: expected at least 2 actions in B, got {n_b}")
        self.n_b, self.mean = int(n_b), float(mean)
        self.observation_space = spaces.Discrete(3)
        self.action_space = spaces.Discrete(self.n_b)
        self.legal_actions = (2, self.n_b, 1)
        self.start_state = A
        self.render_mode = render_mode
        self.P = {A: {a: [(1.0, B, 0.0, False)] if a == LEFT else [(1.0, END, 0.0, True)] for a in range(self.n_b)},
                  B: {a: [(1.0, END, self.mean, True)] for a in range(self.n_b)},
                  END: {a: [(1.0, END, 0.0, True)] for a in range(self.n_b)}}
        self.s = A

    @property
    def action_names(self) -> tuple[str, ...]:
        return ("left", "right") + tuple(f"b{a + 1}" for a in range(2, self.n_b))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.s = A
        return A, {}

    def step(self, action):
        a = int(action)
        if self.s == A:
            self.s = B if a == LEFT else END  # an action A lacks counts as right: the episode ends
            return self.s, 0.0, self.s == END, False, {}
        self.s = END
        return END, float(self.np_random.normal(self.mean, 1.0)), True, False, {}

    def render(self) -> str | None:
        return self.ansi() if self.render_mode == "ansi" else None

    def ansi(self) -> str:
        mark = lambda s: "●" if self.s == s else "○"  # noqa: E731
        return f"[end] ←{self.n_b} actions, N({self.mean:g}, 1)← {mark(B)} B ←left— {mark(A)} A —right→ [end]\n"
