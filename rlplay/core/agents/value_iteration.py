"""Value iteration (Bellman 1957; Sutton & Barto, section 4.4): sweeps of the Bellman optimality backup.

    V(s) ← max_a Σ_{s'} p(s'|s, a) [r + γ V(s') (1 − terminated)]

One sweep over every state is one training step (see :mod:`rlplay.core.agents.planning`).
Between sweeps the agent acts in the world (ε-greedy on the values so far), so you can watch
values spread out from the goal sweep by sweep. Once a sweep changes no value by more than θ the
values have converged and sweeps stop.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rlplay.core.agents.base import Transition, Update
from rlplay.core.agents.planning import Planner, PlanningConfig
from rlplay.core.params import hp


@dataclass(frozen=True)
class ValueIterationConfig(PlanningConfig):
    """Settings of value iteration."""

    gamma: float = hp(0.99, "Discount factor γ for future rewards.", low=0.0, high=1.0)
    theta: float = hp(1e-8, "Converged when no state value changes by more than θ in a sweep.", low=0.0, low_open=True)
    epsilon: float = hp(0.0, "Exploration rate ε while acting between sweeps.", low=0.0, high=1.0)
    epsilon_min: float = hp(0.0, "Floor for ε when it decays.", low=0.0, high=1.0)
    epsilon_decay: float = hp(1.0, "ε is multiplied by this after every episode (1 = no decay).", low=0.0, low_open=True, high=1.0)


class ValueIteration(Planner):
    algo = "value-iteration"
    Config = ValueIterationConfig
    summary = "model-based: Bellman optimality sweeps over the transition model"
    update_rule = "V(s) ← max_a Σ_s' p(s'|s,a)[r + γV(s')]"

    def state_value(self, q: np.ndarray, states: slice | int) -> np.ndarray | float:
        return q[states].max(axis=-1)

    def act(self, obs: Any) -> int:
        if self.config.epsilon > 0 and self.rng.random() < self.config.epsilon:
            return int(self.rng.integers(self.world.n_actions))
        return self.greedy(obs)

    def learn(self, t: Transition) -> Update:
        if self.converged:
            return Update("sweep", note=f"converged after {self.sweeps} sweeps; no update")
        return self.sweep_update(t)
