"""Upper-confidence-bound action selection for bandits (Sutton & Barto, section 2.7, Figure 2.4).

    A_t ← argmax_a [Q(a) + c √(ln t / N(a))],   an arm never pulled first
    Q(A) ← Q(A) + α [R − Q(A)],   α = 1/N(A) unless a constant α is set

The bonus shrinks as an arm is pulled and grows slowly for the others: exploration aimed at arms
whose estimates are still uncertain, instead of ε-greedy's blind tries.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from rlplay.core.agents.bandit import BanditAgent, step_size
from rlplay.core.agents.base import Transition, Update
from rlplay.core.params import hp


@dataclass(frozen=True)
class UCBConfig:
    c: float = hp(2.0, "Exploration c: the weight of the uncertainty bonus √(ln t / N(a)).", low=0.0)
    alpha: float | None = step_size("1/N(a), the sample average of the arm's rewards.")
    q_init: float = hp(0.0, "Initial estimate Q1(a) of every arm.", live=False)


class UCB(BanditAgent):
    algo = "ucb"
    Config = UCBConfig
    summary = "bandits: the arm with the best upper confidence bound Q(a) + c√(ln t / N(a))"
    update_rule = "A ← argmax_a Q(a) + c√(ln t / N(a)); Q(A) ← Q(A) + α[R − Q(A)]"

    def act(self, obs: Any) -> int:
        untried = [a for a in range(self.k) if self.n[a] == 0]
        if untried:  # N(a) = 0 makes a an maximizing action
            return untried[min(int(self._uniform() * len(untried)), len(untried) - 1)]
        log_t, c = math.log(self.t + 1), self.config.c  # t counts from 1 at the pull being chosen
        return self._argmax([q + c * math.sqrt(log_t / n) for q, n in zip(self.q, self.n)])

    def learn(self, t: Transition) -> Update:
        return self.average(t, self.config.alpha)
