"""Episodic semi-gradient n-step SARSA with tile coding (Sutton & Barto, section 10.2; Figures 10.3, 10.4).

    G = R_{τ+1} + γ R_{τ+2} + … + γ^{n−1} R_{τ+n} + γ^n q̂(S_{τ+n}, A_{τ+n}, w)
    w ← w + α [G − q̂(S_τ, A_τ, w)] ∇q̂(S_τ, A_τ, w)

Each step's (active tiles, reward) waits in a queue of n; when the n-th reward is in, the oldest
is updated. At the episode's end the rest are updated with returns that stop there (terminated),
or end with γ^k q̂(S', A') (truncated by a time limit). n = 1 is semi-gradient SARSA.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

from rlplay.core.agents.base import Transition, Update, World, n_step_return
from rlplay.core.agents.linear import TileCodedAgent, TileConfig
from rlplay.core.params import hp


@dataclass(frozen=True)
class NStepTileConfig(TileConfig):
    """Settings of n-step semi-gradient SARSA."""

    n: int = hp(8, "Steps of real rewards before bootstrapping from q̂ (1: one-step SARSA).", low=1, high=10_000, live=False)


class NStepSemiGradientSarsa(TileCodedAgent):
    algo = "n-step-semi-gradient-sarsa"
    Config = NStepTileConfig
    summary = "n-step SARSA with a linear tile-coded q̂ (continuous observations)"
    update_rule = "w ← w + α[Σ γ^k r_{τ+k+1} + γ^n q̂(s_{τ+n},a_{τ+n}) − q̂(s_τ,a_τ)] ∇q̂(s_τ,a_τ)"

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        self.queue: deque[tuple[list[int], float]] = deque()  # (active tiles of (S_τ, A_τ), R_{τ+1})
        self._next: tuple[Any, int] | None = None

    def act(self, obs: Any) -> int:
        pending, self._next = self._next, None
        if pending is not None and pending[0] is obs:
            return pending[1]
        return self.epsilon_greedy(obs)

    def learn(self, t: Transition) -> Update:
        self.queue.append((self.features(t.obs)[t.action], t.reward))
        if t.terminated or t.truncated:
            tail, next_action = 0.0, None
            if t.truncated:
                next_action = self.epsilon_greedy(t.next_obs)
                tail = self.q_values(self.features(t.next_obs))[next_action]
            update = None
            while self.queue:  # the rest of the episode, oldest first
                update = self.update(self.queue[0][0], n_step_return(self.queue, self.config.gamma, tail), next_action)
                self.queue.popleft()
            return update
        next_action = self.epsilon_greedy(t.next_obs)
        self._next = (t.next_obs, next_action)
        if len(self.queue) < self.config.n:
            return Update("stored", next_action=next_action, note=f"{len(self.queue)} of {self.config.n} rewards gathered")
        tail = self.q_values(self.features(t.next_obs))[next_action]
        update = self.update(self.queue[0][0], n_step_return(self.queue, self.config.gamma, tail), next_action)
        self.queue.popleft()
        return update

    def end_episode(self):
        self.queue.clear()
        self._next = None
        return super().end_episode()
