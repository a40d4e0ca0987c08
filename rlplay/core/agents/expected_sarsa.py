"""Expected SARSA (van Seijen et al. 2009): the SARSA target averaged over the ε-greedy policy.

    Q(s, a) ← Q(s, a) + α [r + γ Σ_a' π(a'|s') Q(s', a') − Q(s, a)]

Same fixed point as SARSA, less variance: no sampled a' in the target.
"""

from __future__ import annotations

from rlplay.core.agents.base import Transition, Update
from rlplay.core.agents.tabular import TabularAgent


class ExpectedSarsa(TabularAgent):
    algo = "expected-sarsa"
    summary = "TD control with the expected value of the ε-greedy policy"
    update_rule = "Q(s,a) ← Q(s,a) + α[r + γ Σ_a' π(a'|s') Q(s',a') − Q(s,a)]"

    def learn(self, t: Transition) -> Update:
        cfg = self.config
        if t.terminated:
            return self.td_update(t, t.reward)
        nxt = self.q[t.next_obs]
        # ε spread evenly over all actions, the rest on a greedy one (any of ties: they share the max).
        expected = cfg.epsilon * sum(nxt) / self.n_actions + (1.0 - cfg.epsilon) * max(nxt)
        return self.td_update(t, t.reward + cfg.gamma * expected)
