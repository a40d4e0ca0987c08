"""Q-learning (Watkins 1989): off-policy TD control.

    Q(s, a) ← Q(s, a) + α [r + γ max_a' Q(s', a') − Q(s, a)]

The target bootstraps from the best next action whatever the agent does next, so it learns the
optimal policy's values while exploring (on the cliff: the risky edge path).
"""

from __future__ import annotations

from rlplay.core.agents.base import Transition, Update
from rlplay.core.agents.tabular import TabularAgent


class QLearning(TabularAgent):
    algo = "q-learning"
    summary = "off-policy TD control: bootstraps from max Q(s', ·)"
    update_rule = "Q(s,a) ← Q(s,a) + α[r + γ max_a' Q(s',a') − Q(s,a)]"

    def learn(self, t: Transition) -> Update:
        # A terminal next state has value 0; a truncated one still has its estimated value.
        target = t.reward if t.terminated else t.reward + self.config.gamma * max(self.q[t.next_obs])
        return self.td_update(t, target)
