"""Episodic semi-gradient SARSA with tile coding (Sutton & Barto, section 10.1; Figures 10.1, 10.2).

    w ← w + α [R + γ q̂(S', A', w) − q̂(S, A, w)] ∇q̂(S, A, w),   A' ~ ε-greedy(S')

q̂ is linear in tile-coded features, so ∇q̂(S, A, w) is 1 on the active tiles of (S, A) and 0
elsewhere. "Semi-gradient": the target's own dependence on w is ignored.
"""

from __future__ import annotations

from typing import Any

from rlplay.core.agents.base import Transition, Update
from rlplay.core.agents.linear import TileCodedAgent


class SemiGradientSarsa(TileCodedAgent):
    algo = "semi-gradient-sarsa"
    summary = "SARSA with a linear tile-coded q̂ (continuous observations)"
    update_rule = "w ← w + α[r + γ q̂(s',a') − q̂(s,a)] ∇q̂(s,a), tile-coded, a' ε-greedy"

    _next: tuple[Any, int] | None = None  # (s', a') chosen by the last update

    def act(self, obs: Any) -> int:
        pending, self._next = self._next, None
        if pending is not None and pending[0] is obs:
            return pending[1]
        return self.epsilon_greedy(obs)

    def learn(self, t: Transition) -> Update:
        active = self.features(t.obs)[t.action]
        if t.terminated:
            return self.update(active, t.reward)
        next_action = self.epsilon_greedy(t.next_obs)
        if not t.truncated:  # a truncated episode restarts elsewhere: a' is never taken
            self._next = (t.next_obs, next_action)
        target = t.reward + self.config.gamma * self.q_values(self.features(t.next_obs))[next_action]
        return self.update(active, target, next_action)

    def end_episode(self):
        self._next = None
        return super().end_episode()
