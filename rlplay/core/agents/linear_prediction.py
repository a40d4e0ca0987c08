"""What the linear prediction agents share: v̂(s, w) = w · x(s) for the fixed policy being run.

They estimate the value of the policy the world runs (the 1000-state random walk has one action:
the walk), so acting is uniform over the actions and there is no greedy improvement. The features
x(s) are a table made once (:mod:`rlplay.core.approx.bases`); ``view`` hands out v̂ for every state.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from rlplay.core.agents.base import Agent, AgentView, World
from rlplay.core.approx.bases import KINDS, feature_table
from rlplay.core.params import hp


@dataclass(frozen=True)
class PredictionConfig:
    """Settings of the linear prediction agents."""

    alpha: float = hp(2e-5, "Step size α of each gradient step on w.", low=0.0, low_open=True, high=1.0)
    gamma: float = hp(1.0, "Discount factor γ.", low=0.0, high=1.0)
    features: str = hp("aggregation", "The features x(s): state aggregation, a polynomial or a Fourier basis.", choices=KINDS, live=False)
    groups: int = hp(10, "Groups of neighbouring states (state aggregation).", low=1, high=100_000, live=False)
    order: int = hp(5, "Order of the polynomial or Fourier basis (order + 1 features).", low=0, high=100, live=False)


class LinearPrediction(Agent):
    Config = PredictionConfig

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        if world.n_states is None:
            raise ValueError("linear prediction here needs a discrete observation space")
        self.x = feature_table(config.features, world.n_states, config.groups, config.order)
        self.w = np.zeros(self.x.shape[1])

    def value(self, s: int) -> float:
        return float(self.x[s] @ self.w)

    def act(self, obs: Any) -> int:
        n = self.world.n_actions
        return 0 if n == 1 else int(self.rng.integers(n))

    def greedy(self, obs: Any) -> int:
        return 0  # the policy is the world's: nothing to be greedy about

    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:
        values = self.x @ self.w
        current = {"v": float(values[int(obs)])} if obs is not None else {}
        return AgentView(current=current, values=values, stats={"features": self.x.shape[1]})

    def state_dict(self) -> dict[str, Any]:
        return {"weights": self.w.copy()}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        w = np.asarray(state["weights"], dtype=np.float64)
        if w.shape != self.w.shape:
            raise ValueError(f"the saved weights have {w.size} features; these settings make {self.w.size}")
        self.w = w.copy()
