"""My tabular agent: TD control with a Q-table, for rlplay.

Train it:    rlplay train cliff --algo THIS_FILE.py:MyAgent
Watch it:    rlplay play cliff --algo THIS_FILE.py:MyAgent    (n steps by hand; save the file to reload it)
Grade it:    rlplay grade THIS_FILE.py:MyAgent --as q-learning

TabularAgent (rlplay/core/agents/tabular.py) gives you:
  self.q[s][a]          the Q-table: a list of lists of floats, one row per state
  self.config           the settings below (alpha, gamma, epsilon, ...)
  self.epsilon_greedy(s) an ε-greedy action from your Q-table, with the agent's seeded draws
  self.td_update(t, target) Q(s,a) ← Q(s,a) + α [target − Q(s,a)], returning the inspector's Update
and greedy(), view(), state_dict() and load_state_dict(), so the values, arrows, evaluation
and save/load all work from self.q.
"""

from __future__ import annotations

from dataclasses import dataclass

from rlplay.core.agents import Transition, Update
from rlplay.core.agents.tabular import TabularAgent, TabularConfig
from rlplay.core.params import hp


@dataclass(frozen=True)
class MyConfig(TabularConfig):
    # Every hp(...) field is a setting: a field in the playground's panel, a --set NAME=VALUE flag
    # and a key of a scene's [agent] table. TabularConfig already has alpha, gamma, epsilon, ...
    alpha: float = hp(0.5, "Step size α.", low=0.0, low_open=True, high=1.0)


class MyAgent(TabularAgent):
    Config = MyConfig
    summary = "my TD control agent"
    update_rule = "Q(s,a) ← Q(s,a) + α[target − Q(s,a)]"  # shown with the inspector's numbers

    def act(self, obs: int) -> int:
        # The action to take while training: explore with probability ε.
        return self.epsilon_greedy(obs)

    def learn(self, t: Transition) -> Update:
        # t.obs, t.action, t.reward, t.next_obs, t.terminated (the episode ended: next_obs has
        # no value), t.truncated (a time limit cut it: next_obs still has its value).
        #
        # TODO: compute the TD target and update the table, e.g. for Q-learning:
        #     best_next = 0.0 if t.terminated else max(self.q[t.next_obs])
        #     return self.td_update(t, t.reward + self.config.gamma * best_next)
        return Update("td", note="write the update in learn(): target = r + γ max Q(s′,·), then self.td_update(t, target)")
