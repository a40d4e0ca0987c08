"""SARSA (Rummery & Niranjan 1994): on-policy TD control.

    Q(s, a) ← Q(s, a) + α [r + γ Q(s', a') − Q(s, a)],   a' ~ ε-greedy(s')

a' is chosen here, before the update, and is the action the agent takes next: the target follows
the policy actually being run, exploration included (on the cliff: the safer path).
"""

from __future__ import annotations

from typing import Any

from rlplay.core.agents.base import Transition, Update
from rlplay.core.agents.tabular import TabularAgent


class Sarsa(TabularAgent):
    algo = "sarsa"
    summary = "on-policy TD control: bootstraps from the next action taken"
    update_rule = "Q(s,a) ← Q(s,a) + α[r + γ Q(s',a') − Q(s,a)], a' ε-greedy"

    on_policy = True
    _next: tuple[Any, int] | None = None  # (s', a') chosen by the last update

    def taken_over(self) -> None:
        self._next = None  # a' was not taken: the person chose instead

    def act(self, obs: Any) -> int:
        pending, self._next = self._next, None
        if pending is not None and pending[0] == obs:
            return pending[1]
        return self.epsilon_greedy(obs)

    def learn(self, t: Transition) -> Update:
        if t.terminated:
            return self.td_update(t, t.reward)
        next_action = self.epsilon_greedy(t.next_obs)
        if not t.truncated:  # a truncated episode restarts elsewhere: a' is never taken
            self._next = (t.next_obs, next_action)
        target = t.reward + self.config.gamma * self.q[t.next_obs][next_action]
        return self.td_update(t, target, next_action)

    def end_episode(self):
        self._next = None
        return super().end_episode()
