"""Watkins's Q(λ) (Watkins 1989; Sutton & Barto §12.10): Q-learning with eligibility traces.

    a' ~ ε-greedy(s'),   a* = argmax_b Q(s', b)   (a* = a' when a' ties for the best)
    δ = r + γ Q(s', a*) − Q(s, a)
    e(s, a) ← e(s, a) + 1 (or 1);   for every pair:  Q ← Q + α δ e
    e ← γ λ e if a' = a*, else e ← 0

The targets are the greedy policy's, so the traces may only follow the path while the agent
acts greedily: after an exploratory action the earlier pairs' credit would be for a policy
that is not the one being learned, and the traces are cut.
"""

from __future__ import annotations

from typing import ClassVar

from rlplay.core.agents.base import Transition
from rlplay.core.agents.sarsa_lambda import SarsaLambda


class QLambda(SarsaLambda):
    algo = "q-lambda"
    summary = "Watkins's Q(λ): Q-learning with traces, cut after an exploratory action"
    update_rule: ClassVar[str] = "δ = r + γ max_b Q(s',b) − Q(s,a);  ∀(s,a): Q ← Q + α δ e;  e ← γ λ e if a' greedy, else 0"

    def bootstrap(self, t: Transition, next_action: int) -> tuple[float, bool]:
        row = self.q[t.next_obs]
        best = max(row)
        return best, row[next_action] == best
