"""What the tabular TD agents share: a Q-table, ε-greedy acting and the common settings.

The Q-table is kept as a list of Python lists: the per-step max/argmax over a handful of actions
is several times faster on lists than on numpy rows, and training speed is what people watch.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from rlplay.core.agents.base import Agent, AgentView, Transition, Update, World
from rlplay.core.params import hp


@dataclass(frozen=True)
class TabularConfig:
    """Settings of the tabular TD methods (Q-learning, SARSA, Expected SARSA)."""

    alpha: float = hp(0.1, "Step size α: how far each update moves Q(s, a) toward its target.", low=0.0, low_open=True, high=1.0)
    gamma: float = hp(0.99, "Discount factor γ for future rewards.", low=0.0, high=1.0)
    epsilon: float = hp(0.1, "Exploration rate ε: chance of a random action.", low=0.0, high=1.0)
    epsilon_min: float = hp(0.0, "Floor for ε when it decays.", low=0.0, high=1.0)
    epsilon_decay: float = hp(1.0, "ε is multiplied by this after every episode (1 = no decay).", low=0.0, low_open=True, high=1.0)
    q_init: float = hp(0.0, "Initial value of every Q(s, a); optimistic values explore.", live=False)


class TabularAgent(Agent):
    Config = TabularConfig

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        if world.n_states is None:
            raise ValueError("tabular agents need a discrete observation space")
        self.n_actions = world.n_actions
        self.q = [[float(config.q_init)] * self.n_actions for _ in range(world.n_states)]
        # Numpy's random() and integers() cost ~10x a plain Python float draw; a bit generator
        # seeded from self.rng keeps runs reproducible while the hot loop stays cheap.
        self._random = np.random.Generator(np.random.PCG64(self.rng.integers(2**63))).random
        self._draws: list[float] = []

    def _uniform(self) -> float:
        # Draws come in blocks of 1024: one numpy call instead of one per step.
        if not self._draws:
            self._draws = self._random(1024).tolist()
        return self._draws.pop()

    def _best(self, row: list[float]) -> int:
        return row.index(max(row))

    def epsilon_greedy(self, s: int) -> int:
        if self._uniform() < self.config.epsilon:
            return min(int(self._uniform() * self.n_actions), self.n_actions - 1)
        return self._best(self.q[s])

    def act(self, obs: Any) -> int:
        return self.epsilon_greedy(obs)

    def td_update(self, t: Transition, target: float, next_action: int | None = None) -> Update:
        """Q(s, a) ← Q(s, a) + α [target − Q(s, a)]: the step all TD methods share; they differ in the target."""
        row = self.q[t.obs]
        before = row[t.action]
        error = target - before
        row[t.action] = before + self.config.alpha * error
        return Update("td", target, error, before, row[t.action], next_action=next_action)

    def greedy(self, obs: Any) -> int:
        return self._best(self.q[obs])

    def view(self, obs: Any) -> AgentView:
        table = np.array(self.q, dtype=np.float64)
        return AgentView(
            current={"q": tuple(self.q[obs])} if obs is not None else {},
            q_table=table, values=table.max(axis=1), greedy=table.argmax(axis=1),
        )

    def state_dict(self) -> dict[str, Any]:
        return {"q_table": np.array(self.q, dtype=np.float64)}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        table = np.asarray(state["q_table"], dtype=np.float64)
        if table.shape != (len(self.q), self.n_actions):
            raise ValueError(f"the Q-table is {table.shape[0]}×{table.shape[1]}; this world needs {len(self.q)}×{self.n_actions}")
        self.q = table.tolist()
