"""Value iteration (Bellman 1957): model-based planning over the world's transition model.

    V(s) ← max_a Σ_{s'} P(s'|s, a) [r + γ V(s') (1 − terminated)]

One sweep over every state is one training step. Between sweeps the agent acts in the world
(ε-greedy on the values so far), so you can watch values spread out from the goal sweep by sweep.
Once a sweep changes no value by more than θ the values have converged and sweeps stop.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from rlplay.core.agents.base import Agent, AgentView, Transition, Update, World
from rlplay.core.params import hp


@dataclass(frozen=True)
class ValueIterationConfig:
    """Settings of value iteration."""

    gamma: float = hp(0.99, "Discount factor γ for future rewards.", low=0.0, high=1.0)
    theta: float = hp(1e-8, "Converged when no state value changes by more than θ in a sweep.", low=0.0, low_open=True)
    epsilon: float = hp(0.0, "Exploration rate ε while acting between sweeps.", low=0.0, high=1.0)
    epsilon_min: float = hp(0.0, "Floor for ε when it decays.", low=0.0, high=1.0)
    epsilon_decay: float = hp(1.0, "ε is multiplied by this after every episode (1 = no decay).", low=0.0, low_open=True, high=1.0)


class ValueIteration(Agent):
    algo = "value-iteration"
    Config = ValueIterationConfig
    needs_model = True
    summary = "model-based: Bellman optimality sweeps over the transition model"

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        if world.model is None or world.n_states is None:
            raise ValueError("value iteration needs the world's transition model")
        n_s, n_a = world.n_states, world.n_actions
        # The model as arrays: for each (s, a) its outcomes as parallel index/probability/reward lists.
        rows = [(s, a, p, s2, r, float(done)) for s in range(n_s) for a in range(n_a) for p, s2, r, done in world.model[s][a]]
        arr = np.array([row[:2] for row in rows], dtype=np.int64)
        self._sa = arr[:, 0] * n_a + arr[:, 1]
        self._p = np.array([row[2] for row in rows])
        self._s2 = np.array([row[3] for row in rows], dtype=np.int64)
        self._r = np.array([row[4] for row in rows])
        self._live = 1.0 - np.array([row[5] for row in rows])
        self.v = np.zeros(n_s)
        self.q = np.zeros((n_s, n_a))
        self.sweeps = 0
        self.last_delta = float("inf")

    @property
    def converged(self) -> bool:
        return self.last_delta <= self.config.theta

    def sweep(self) -> float:
        """One synchronous Bellman optimality backup of every state; returns the largest change."""
        contrib = self._p * (self._r + self.config.gamma * self.v[self._s2] * self._live)
        q = np.bincount(self._sa, weights=contrib, minlength=self.q.size).reshape(self.q.shape)
        v = q.max(axis=1)
        delta = float(np.max(np.abs(v - self.v))) if v.size else 0.0
        self.q, self.v = q, v
        self.sweeps += 1
        self.last_delta = delta
        return delta

    def act(self, obs: Any) -> int:
        if self.config.epsilon > 0 and self.rng.random() < self.config.epsilon:
            return int(self.rng.integers(self.world.n_actions))
        return self.greedy(obs)

    def greedy(self, obs: Any) -> int:
        return int(np.argmax(self.q[obs]))

    def learn(self, t: Transition) -> Update:
        if self.converged:
            return Update("sweep", note=f"converged after {self.sweeps} sweeps; no update")
        before = float(self.v[t.obs])
        delta = self.sweep()
        return Update("sweep", q_before=before, q_after=float(self.v[t.obs]),
                      note=f"sweep {self.sweeps}: largest change {delta:.3g}")

    def view(self, obs: Any) -> AgentView:
        return AgentView(
            current={"q": tuple(map(float, self.q[obs]))} if obs is not None else {},
            q_table=self.q.copy(), values=self.v.copy(), greedy=self.q.argmax(axis=1),
            stats={"sweeps": self.sweeps, "delta": self.last_delta, "converged": self.converged},
        )

    def state_dict(self) -> dict[str, Any]:
        return {"values": self.v.copy(), "q_table": self.q.copy(), "sweeps": self.sweeps, "last_delta": self.last_delta}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        v, q = np.asarray(state["values"], dtype=np.float64), np.asarray(state["q_table"], dtype=np.float64)
        if v.shape != self.v.shape or q.shape != self.q.shape:
            raise ValueError(f"the saved values cover {v.shape[0]} states; this world has {self.v.shape[0]}")
        self.v, self.q = v, q
        self.sweeps, self.last_delta = int(state["sweeps"]), float(state["last_delta"])
