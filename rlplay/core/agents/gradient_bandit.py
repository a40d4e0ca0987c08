"""The gradient bandit (Sutton & Barto, section 2.8, Figure 2.5): preferences H(a), a soft-max policy.

    π(a) = e^{H(a)} / Σ_b e^{H(b)};   A ~ π
    H(A) ← H(A) + α (R − R̄)(1 − π(A));   H(a) ← H(a) − α (R − R̄) π(a) for a ≠ A

R̄ is the average of all rewards so far (with the baseline) or 0 (without): with q* around +4
(the figure's testbed) no baseline makes every reward look good and learning is much slower.
The bars show H; Q(a) is still kept as sample averages, for the inspector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from rlplay.core.agents.bandit import BanditAgent
from rlplay.core.agents.base import Transition, Update
from rlplay.core.params import hp


@dataclass(frozen=True)
class GradientBanditConfig:
    alpha: float = hp(0.1, "Step size α of the preference update.", low=0.0, low_open=True)
    baseline: bool = hp(True, "Compare each reward with the average reward so far (false: with 0).")


class GradientBandit(BanditAgent):
    algo = "gradient-bandit"
    Config = GradientBanditConfig
    summary = "bandits: soft-max over preferences H(a), a stochastic gradient step per pull"
    update_rule = "H(a) ← H(a) + α(R − R̄)(1[a=A] − π(a))"

    def __init__(self, world, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        self.h = [0.0] * self.k
        self.mean_reward = 0.0

    def policy(self) -> list[float]:
        top = max(self.h)
        e = [math.exp(h - top) for h in self.h]
        total = sum(e)
        return [x / total for x in e]

    def act(self, obs: Any) -> int:
        u, acc = self._uniform(), 0.0
        for a, p in enumerate(self.policy()):
            acc += p
            if u < acc:
                return a
        return self.k - 1

    def greedy(self, obs: Any) -> int:
        return self.h.index(max(self.h))

    def learn(self, t: Transition) -> Update:
        pi = self.policy()
        update = self.average(t, None)  # Q as sample averages, shown by the inspector
        if self.config.baseline:
            self.mean_reward += (t.reward - self.mean_reward) / self.t
        step = self.config.alpha * (t.reward - (self.mean_reward if self.config.baseline else 0.0))
        before = self.h[t.action]
        self.h = [h + step * ((1.0 if a == t.action else 0.0) - p) for a, (h, p) in enumerate(zip(self.h, pi))]
        return Update("td", update.td_target, t.reward - self.mean_reward, before, self.h[t.action],
                      note=f"R̄ {self.mean_reward:+.3f}" if self.config.baseline else "no baseline")

    def preferences(self) -> list[float]:
        return self.h

    def state_dict(self) -> dict[str, Any]:
        import numpy as np

        return {**super().state_dict(), "preferences": np.array(self.h), "mean_reward": self.mean_reward}

    def load_state_dict(self, state) -> None:
        super().load_state_dict(state)
        self.h = [float(v) for v in state.get("preferences", [0.0] * self.k)]
        self.mean_reward = float(state.get("mean_reward", 0.0))
