"""n-step SARSA (Sutton & Barto, section 7.2): on-policy TD control with n-step returns.

    G ← R_{τ+1} + γ R_{τ+2} + … + γ^{n−1} R_{τ+n} + γ^n Q(S_{τ+n}, A_{τ+n})     (to the episode's end)
    Q(S_τ, A_τ) ← Q(S_τ, A_τ) + α [G − Q(S_τ, A_τ)]

n = 1 is one-step SARSA. Each update waits n steps for its rewards, so a goal's reward reaches n
state-action pairs of one episode at once (Figure 7.4): fewer episodes on the grid scenes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rlplay.core.agents.base import Transition, Update
from rlplay.core.agents.tabular import TabularAgent, TabularConfig
from rlplay.core.params import hp


@dataclass(frozen=True)
class NStepSarsaConfig(TabularConfig):
    n: int = hp(4, "Steps before bootstrapping: 1 is one-step SARSA.", type=int, low=1, live=False)


class NStepSarsa(TabularAgent):
    algo = "n-step-sarsa"
    Config = NStepSarsaConfig
    summary = "on-policy TD control with n-step returns"
    update_rule = "Q(S_τ,A_τ) ← Q(S_τ,A_τ) + α[Σ γ^k R_{τ+k+1} + γ^n Q(S_{τ+n},A_{τ+n}) − Q(S_τ,A_τ)]"

    def __init__(self, world, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        self.steps: list[tuple[int, int, float]] = []  # (S_t, A_t, R_{t+1}) of this episode, not yet updated
        self._next: int | None = None

    def act(self, obs: Any) -> int:
        if self._next is not None:  # chosen when the last step was learned: the A_{t+1} its target used
            action, self._next = self._next, None
            return action
        return self.epsilon_greedy(obs)

    def _target(self, start: int, tail: float) -> float:
        gamma, g = self.config.gamma, tail
        for _, _, r in reversed(self.steps[start:]):
            g = r + gamma * g
        return g

    def _update_first(self, tail: float) -> Update:
        s, a, _ = self.steps[0]
        row, target = self.q[s], self._target(0, tail)
        before = row[a]
        row[a] = before + self.config.alpha * (target - before)
        self.steps.pop(0)
        return Update("td", target, target - before, before, row[a])

    def learn(self, t: Transition) -> Update:
        self.steps.append((t.obs, t.action, t.reward))
        if t.terminated or t.truncated:
            tail = 0.0
            if t.truncated:  # cut by a time limit: the next state still has a value (its greedy one)
                tail = max(self.q[t.next_obs])
            update = Update("stored")
            while self.steps:
                update = self._update_first(tail)
            self._next = None
            return update
        self._next = self.epsilon_greedy(t.next_obs)
        if len(self.steps) < self.config.n:
            return Update("stored", next_action=self._next, note=f"{self.config.n - len(self.steps)} more steps before the first update")
        update = self._update_first(self.q[t.next_obs][self._next])
        return update._replace(next_action=self._next)
