"""The k-armed bandit (Sutton & Barto, chapter 2): one state, k arms, one pull is one step.

The true values q*(a) are drawn from N(``mean``, 1) when the env is reset with a seed (each run
its own problem, as in the book's testbed) and kept by resets without one, so a run of 1,000
one-step episodes is 1,000 pulls of the same bandit. A pull of arm a pays N(q*(a), 1). With
``walk`` > 0 the problem is nonstationary (Exercise 2.5): after every pull each q*(a) takes an
independent N(0, ``walk``) step; ``equal_start`` starts them all at ``mean`` (as the exercise does).

Every pull ends its episode (``terminated``), and ``info["optimal"]`` says whether the arm pulled
was a best one before the pull: the metrics line of the episode carries it.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class Bandit(gym.Env):
    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, k: int = 10, mean: float = 0.0, walk: float = 0.0, equal_start: bool = False,
                 render_mode: str | None = None) -> None:
        if k < 2:
            raise ValueError(f"k: expected at least 2 arms, got {k}")
        if walk < 0:
            raise ValueError(f"walk: expected a standard deviation >= 0, got {walk}")
        self.k, self.mean, self.walk, self.equal_start = int(k), float(mean), float(walk), bool(equal_start)
        self.observation_space = spaces.Discrete(1)
        self.action_space = spaces.Discrete(self.k)
        self.render_mode = render_mode
        self.q_star: np.ndarray | None = None
        self.s = 0
        self.pulls = np.zeros(self.k, dtype=np.int64)
        self.last_action: int | None = None
        self.optimal_pulls = 0
        self.recent: deque[bool] = deque(maxlen=100)  # the last pulls: were they of a best arm?

    @property
    def action_names(self) -> tuple[str, ...]:
        return tuple(f"arm {a + 1}" for a in range(self.k))

    def optimal_arms(self) -> np.ndarray:
        return np.flatnonzero(self.q_star == self.q_star.max())

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is not None or self.q_star is None:  # a new problem; otherwise the same bandit goes on
            self.q_star = np.full(self.k, self.mean) if self.equal_start else self.np_random.normal(self.mean, 1.0, self.k)
            self.pulls[:] = 0
            self.optimal_pulls = 0
            self.recent.clear()
        return 0, {}

    def step(self, action):
        a = int(action)
        q = self.q_star
        optimal = bool(q[a] >= q.max())
        reward = float(q[a] + self.np_random.standard_normal())
        if self.walk:
            q += self.np_random.normal(0.0, self.walk, self.k)
        self.pulls[a] += 1
        self.last_action = a
        self.optimal_pulls += optimal
        self.recent.append(optimal)
        return 0, reward, True, False, {"optimal": optimal}

    def view_extra(self) -> dict[str, Any]:
        """What the playground's bandit view draws (copied: the trainer goes on changing q*)."""
        if self.q_star is None:
            return {}
        total = int(self.pulls.sum())
        return {"q_star": tuple(self.q_star.tolist()), "pulls": tuple(self.pulls.tolist()),
                "recent_optimal": sum(self.recent) / len(self.recent) if self.recent else None,
                "optimal_share": self.optimal_pulls / total if total else 0.0}

    def render(self) -> str | None:
        return self.ansi() if self.render_mode == "ansi" else None

    def ansi(self) -> str:
        """q*(a) of each arm as a bar, the best arm starred, with its pulls."""
        if self.q_star is None:
            return "not reset yet\n"
        best = set(self.optimal_arms().tolist())
        lines = []
        for a, q in enumerate(self.q_star):
            bar = "█" * int(round(max(q + 3.0, 0.0) * 4))
            lines.append(f"{'*' if a in best else ' '}arm {a + 1:2} q* {q:+.2f} {bar:<24} {self.pulls[a]} pulls")
        return "\n".join(lines) + "\n"
