"""ε-greedy action-value methods for bandits (Sutton & Barto, sections 2.2–2.6).

    A ← argmax_a Q(a) with probability 1 − ε, else a uniformly random arm
    Q(A) ← Q(A) + α [R − Q(A)],   α = 1/N(A) (sample averages) unless a constant α is set

A constant α weights recent rewards more (the nonstationary bandit, section 2.5); an optimistic
``q_init`` (5, with ε = 0 and α = 0.1: Figure 2.3) makes a greedy agent try every arm.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rlplay.core.agents.bandit import BanditAgent, step_size
from rlplay.core.agents.base import Transition, Update
from rlplay.core.params import hp


@dataclass(frozen=True)
class EpsilonGreedyConfig:
    epsilon: float = hp(0.1, "Exploration rate ε: chance of a random arm.", low=0.0, high=1.0)
    alpha: float | None = step_size("1/N(a), the sample average of the arm's rewards.")
    q_init: float = hp(0.0, "Initial estimate Q1(a) of every arm; optimistic values explore.", live=False)


class EpsilonGreedy(BanditAgent):
    algo = "epsilon-greedy"
    Config = EpsilonGreedyConfig
    summary = "bandits: ε-greedy on sample averages or a constant step size"
    update_rule = "Q(A) ← Q(A) + α[R − Q(A)], α = 1/N(A) or constant"

    def act(self, obs: Any) -> int:
        if self._uniform() < self.config.epsilon:
            return min(int(self._uniform() * self.k), self.k - 1)
        return self._argmax(self.q)

    def learn(self, t: Transition) -> Update:
        return self.average(t, self.config.alpha)
