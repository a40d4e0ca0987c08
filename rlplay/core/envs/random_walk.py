"""The random walk of Sutton & Barto's Example 6.2 (5 states) and Figure 7.2 (19 states).

States 1 … n in a row, with a terminal state at each end (0 and n + 1); every episode starts in
the middle. Two actions, left and right: the fixed policy the prediction agents evaluate is the
equiprobable random one, which is the book's walk. Reaching the right end pays +1, the left end
``left_reward`` (0 in Example 6.2, -1 in Figure 7.2); every other step 0. ``P`` is the model,
so the exact values of the random policy (Example 6.2: 1/6 … 5/6) come from it.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from gymnasium import spaces


class RandomWalk(gym.Env):
    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, n: int = 5, left_reward: float = 0.0, render_mode: str | None = None) -> None:
        if n < 1 or n % 2 == 0:
            raise ValueError(f"n: expected an odd number of states >= 1 (the walk starts in the middle), got {n}")
        self.n, self.left_reward = int(n), float(left_reward)
        self.observation_space = spaces.Discrete(self.n + 2)
        self.action_space = spaces.Discrete(2)
        self.start_state = (self.n + 1) // 2
        self.render_mode = render_mode
        self.P = {s: {a: self._outcomes(s, a) for a in range(2)} for s in range(self.n + 2)}
        self.s = self.start_state

    action_names = ("left", "right")

    def _outcomes(self, s: int, a: int) -> list[tuple[float, int, float, bool]]:
        if s in (0, self.n + 1):  # terminal: absorbing, as in FrozenLake
            return [(1.0, s, 0.0, True)]
        s2 = s - 1 if a == 0 else s + 1
        reward = 1.0 if s2 == self.n + 1 else self.left_reward if s2 == 0 else 0.0
        return [(1.0, s2, reward, s2 in (0, self.n + 1))]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.s = self.start_state
        return self.s, {}

    def step(self, action):
        _, s2, reward, done = self.P[self.s][int(action)][0]
        self.s = s2
        return s2, reward, done, False, {}

    def render(self) -> str | None:
        return self.ansi() if self.render_mode == "ansi" else None

    def ansi(self) -> str:
        cells = ["■"] + [chr(ord("A") + i) if self.n <= 26 else "·" for i in range(self.n)] + ["■"]
        cells[self.s] = "●"
        return " ".join(cells) + "\n"
