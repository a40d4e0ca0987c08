"""n-step semi-gradient TD prediction (Sutton & Barto, section 9.4's n-step form; Figure 9.2, right).

    G = R_{τ+1} + γ R_{τ+2} + … + γ^{n−1} R_{τ+n} + γ^n v̂(S_{τ+n}, w)     (the sum stops at the episode's end)
    w ← w + α [G − v̂(S_τ, w)] ∇v̂(S_τ, w)

Each step's (S_τ, R_{τ+1}) waits in a queue of n; when the n-th reward is in, the oldest is
updated. At the episode's end the rest are updated with returns that stop there. n = 1 is
``semi-gradient-td``; an n longer than any episode is gradient Monte Carlo.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

from rlplay.core.agents.base import Transition, Update, World, n_step_return
from rlplay.core.agents.linear_prediction import LinearPrediction, PredictionConfig
from rlplay.core.params import hp


@dataclass(frozen=True)
class NStepPredictionConfig(PredictionConfig):
    """Settings of n-step semi-gradient TD."""

    n: int = hp(4, "Steps of real rewards before bootstrapping from v̂ (1: TD(0)).", low=1, high=100_000, live=False)


class NStepSemiGradientTD(LinearPrediction):
    algo = "n-step-semi-gradient-td"
    Config = NStepPredictionConfig
    summary = "n-step semi-gradient TD prediction with linear features"
    update_rule = "w ← w + α[Σ γ^k r_{τ+k+1} + γ^n v̂(s_{τ+n}) − v̂(s_τ)] x(s_τ)"

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        self.queue: deque[tuple[int, float]] = deque()  # (S_τ, R_{τ+1})

    def _update_oldest(self, tail: float) -> Update:
        s, _ = self.queue[0]
        target = n_step_return(self.queue, self.config.gamma, tail)
        before = self.value(s)
        error = target - before
        self.w += self.config.alpha * error * self.x[s]
        self.queue.popleft()
        return Update("td", target, error, before, self.value(s))

    def learn(self, t: Transition) -> Update:
        self.queue.append((int(t.obs), t.reward))
        if t.terminated or t.truncated:
            tail = 0.0 if t.terminated else self.value(int(t.next_obs))
            update = Update("stored")
            while self.queue:  # the rest of the episode, oldest first
                update = self._update_oldest(tail)
            return update
        if len(self.queue) < self.config.n:
            return Update("stored", note=f"{len(self.queue)} of {self.config.n} rewards gathered")
        return self._update_oldest(self.value(int(t.next_obs)))

    def end_episode(self):
        self.queue.clear()
        return super().end_episode()
