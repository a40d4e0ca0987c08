"""Iterative policy evaluation (Sutton & Barto, section 4.1): the value of one fixed policy, sweep by sweep.

    V(s) ← Σ_a π(a|s) Σ_{s'} p(s'|s, a) [r + γ V(s') (1 − terminated)]

The policy is the equiprobable random one (or the world's ``initial_policy``), or a saved agent's greedy one
(``rlplay play --load FILE --algo policy-evaluation``); it never changes. One sweep is one
training step (see :mod:`rlplay.core.agents.planning`) and the agent acts by π between sweeps.
The arrows show the greedy policy for the values so far, every tied action drawn: on the book's
4 × 4 grid (scene ``dp-gridworld``) that is Figure 4.1, column by column.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from rlplay.core.agents.base import Transition, Update, World
from rlplay.core.agents.planning import Planner, PlanningConfig


class PolicyEvaluation(Planner):
    algo = "policy-evaluation"
    Config = PlanningConfig
    summary = "model-based: the value of a fixed policy (random, or a loaded agent's greedy one), sweep by sweep"
    update_rule = "V(s) ← Σ_a π(a|s) Σ_s' p(s'|s,a)[r + γV(s')]"

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        self.pi = np.full((world.n_states, world.n_actions), 1.0 / world.n_actions)  # equiprobable random
        if world.initial_policy is not None:  # the world's own starting policy (Jack's: move nothing)
            self.pi = np.eye(world.n_actions)[np.asarray(world.initial_policy, dtype=np.int64)]

    def state_value(self, q: np.ndarray, states: slice | int) -> np.ndarray | float:
        return (self.pi[states] * q[states]).sum(axis=-1)

    def act(self, obs: Any) -> int:
        return self.sample(self.pi[obs])

    def learn(self, t: Transition) -> Update:
        if self.converged:
            return Update("sweep", note=f"converged after {self.sweeps} sweeps; no update")
        return self.sweep_update(t)

    def state_dict(self) -> dict[str, Any]:
        return {**super().state_dict(), "policy": self.pi.copy()}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """This agent's own state, or another tabular agent's: then its greedy policy is the one evaluated."""
        if "policy" in state:
            pi = np.asarray(state["policy"], dtype=np.float64)
            if pi.shape != self.pi.shape:
                raise ValueError(f"the saved policy is {pi.shape[0]}×{pi.shape[1]}; this world needs {self.pi.shape[0]}×{self.pi.shape[1]}")
            super().load_state_dict(state)
            self.pi = pi
            return
        if "q_table" not in state:
            raise ValueError(f"{self.algo} evaluates a tabular agent's greedy policy; this saved agent has no Q-table")
        q = np.asarray(state["q_table"], dtype=np.float64)
        if q.shape != self.q.shape:
            raise ValueError(f"the Q-table is {q.shape[0]}×{q.shape[1]}; this world needs {self.q.shape[0]}×{self.q.shape[1]}")
        self.pi = np.eye(self.world.n_actions)[q.argmax(axis=1)]  # the agent's greedy action (first of ties)
