"""Gradient Monte Carlo prediction (Sutton & Barto, section 9.3; Figures 9.1, 9.5).

    w ← w + α [G_t − v̂(S_t, w)] ∇v̂(S_t, w),   for every step t of the episode, once it ends

G_t is the real return, so this is true stochastic gradient descent on the μ-weighted squared
error: with linear features it converges to the best fit the features allow (the reference the
figures are checked against). ∇v̂(S_t, w) = x(S_t).
"""

from __future__ import annotations

from typing import Any

from rlplay.core.agents.base import Transition, Update, World
from rlplay.core.agents.linear_prediction import LinearPrediction


class GradientMonteCarlo(LinearPrediction):
    algo = "gradient-mc"
    summary = "gradient Monte Carlo prediction with linear features"
    update_rule = "w ← w + α[G_t − v̂(s_t)] x(s_t) for each step, at the episode's end"

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        self.states: list[int] = []
        self.rewards: list[float] = []

    def learn(self, t: Transition) -> Update:
        self.states.append(int(t.obs))
        self.rewards.append(t.reward)
        if not (t.terminated or t.truncated):
            return Update("stored", note=f"step {len(self.states)} remembered; learning at the episode's end")
        g = self.value(int(t.next_obs)) if t.truncated else 0.0  # a time limit: the rest is estimated
        cfg, largest = self.config, 0.0
        for s, r in zip(reversed(self.states), reversed(self.rewards)):
            g = r + cfg.gamma * g
            error = g - self.value(s)
            self.w += cfg.alpha * error * self.x[s]
            largest = max(largest, abs(error))
        steps = len(self.states)
        self.states, self.rewards = [], []
        return Update("episode", td_target=g, note=f"{steps} updates toward the returns; largest error {largest:.3g}")
