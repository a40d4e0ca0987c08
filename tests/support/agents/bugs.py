"""The classic mistakes, one class each; each must fail the grader's check that names it."""

from rlplay.core.agents import Transition, Update
from rlplay.core.agents.tabular import TabularAgent


class TerminalBootstrap(TabularAgent):
    """Q-learning that bootstraps from a terminal next state."""

    def act(self, obs):
        return self.epsilon_greedy(obs)

    def learn(self, t: Transition) -> Update:
        return self.td_update(t, t.reward + self.config.gamma * max(self.q[t.next_obs]))


class SarsaMax(TabularAgent):
    """SARSA that picks a′ but bootstraps from max Q(s′,·) anyway."""

    _next = None

    def act(self, obs):
        pending, self._next = self._next, None
        return pending[1] if pending is not None and pending[0] == obs else self.epsilon_greedy(obs)

    def learn(self, t: Transition) -> Update:
        if t.terminated:
            return self.td_update(t, t.reward)
        a_next = self.epsilon_greedy(t.next_obs)
        self._next = (t.next_obs, a_next)
        return self.td_update(t, t.reward + self.config.gamma * max(self.q[t.next_obs]), a_next)


class AlphaOnTarget(TabularAgent):
    """Q(s,a) ← Q(s,a) + α·target: α applied to the target instead of the TD error."""

    def act(self, obs):
        return self.epsilon_greedy(obs)

    def learn(self, t: Transition) -> Update:
        target = t.reward if t.terminated else t.reward + self.config.gamma * max(self.q[t.next_obs])
        before = self.q[t.obs][t.action]
        self.q[t.obs][t.action] = before + self.config.alpha * target
        return Update("td", target, target - before, before, self.q[t.obs][t.action])


class NoEpsilon(TabularAgent):
    """Q-learning that never explores: ε is never used."""

    def act(self, obs):
        return self._best(self.q[obs])

    def learn(self, t: Transition) -> Update:
        target = t.reward if t.terminated else t.reward + self.config.gamma * max(self.q[t.next_obs])
        return self.td_update(t, target)
