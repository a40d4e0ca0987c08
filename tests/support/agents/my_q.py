"""Q-learning as a learner writes it: the README's example, and the correct agent the grader must pass."""

from dataclasses import dataclass

from rlplay.core.agents import Transition, Update
from rlplay.core.agents.tabular import TabularAgent, TabularConfig
from rlplay.core.params import hp


@dataclass(frozen=True)
class MyConfig(TabularConfig):
    alpha: float = hp(0.5, "Step size α.", low=0.0, low_open=True, high=1.0)


class MyQ(TabularAgent):
    Config = MyConfig
    summary = "my Q-learning"
    update_rule = "Q(s,a) ← Q(s,a) + α[r + γ max Q(s′,·) − Q(s,a)]"

    def act(self, obs):
        return self.epsilon_greedy(obs)

    def learn(self, t: Transition) -> Update:
        best_next = 0.0 if t.terminated else max(self.q[t.next_obs])
        return self.td_update(t, t.reward + self.config.gamma * best_next)
