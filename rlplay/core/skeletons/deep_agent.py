"""My deep agent: a DQN-shaped Q-network on torch, for rlplay.

Train it:    rlplay train cartpole --algo THIS_FILE.py:MyDeepAgent --episodes 200
Watch it:    rlplay play cartpole --algo THIS_FILE.py:MyDeepAgent

DeepAgent (rlplay/core/agents/deep.py) gives you: self.codec (observations as tensors),
self.network(n_out) (a new network shaped by the settings), self.networks (name -> torch
module: saved and loaded for you), self.optimiser, self.forward(name, obs) (one output row, no
gradient), self.forward_every_state(name) (every state of a grid, for the values and arrows),
self.check_finite(loss) and state_dict().
This skeleton learns online from the last transition (no replay memory, no target network):
add them as rlplay/core/agents/dqn.py does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from rlplay.core.agents import AgentView, Transition, Update, World
from rlplay.core.agents.deep import DeepAgent, DeepConfig
from rlplay.core.params import hp


@dataclass(frozen=True)
class MyDeepConfig(DeepConfig):
    # hp(...) fields become panel fields, --set flags and scene keys; DeepConfig has lr, gamma, ...
    epsilon: float = hp(0.1, "Exploration rate ε.", low=0.0, high=1.0)


class MyDeepAgent(DeepAgent):
    Config = MyDeepConfig
    summary = "my online Q-network"
    update_rule = "loss = (Q(s,a) − [r + γ max_a' Q(s',a')])²"

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        from rlplay.core.agents import _torch  # torch is imported only when an agent is built

        with _torch.seeded(self.torch_seed):
            self.networks["q"] = self.network(self.n_actions)  # hidden_units, hidden_layers, activation, init
        self.optimiser = _torch.adam(list(self.networks["q"].parameters()), config.lr)

    def act(self, obs: Any) -> int:
        if self.rng.random() < self.config.epsilon:
            return int(self.rng.integers(self.n_actions))
        return self.greedy(obs)

    def greedy(self, obs: Any) -> int:
        return int(np.argmax(self.forward("q", obs)))

    def learn(self, t: Transition) -> Update:
        import torch

        self.steps += 1
        q = self.networks["q"](self.codec.one(t.obs))[0, t.action]
        # TODO: the target. Only a real end (terminated) has no next value; a time limit does.
        #     with torch.no_grad():
        #         best_next = 0.0 if t.terminated else float(self.networks["q"](self.codec.one(t.next_obs)).max())
        #     target = t.reward + self.config.gamma * best_next
        target = None
        if target is None:
            return Update("stored", note="write the target in learn(): r + γ max Q(s′,·), 0 after a terminal state")
        loss = (q - torch.tensor(float(target))) ** 2
        self.optimiser.zero_grad()
        loss.backward()
        self.optimiser.step()
        value = float(loss.item())
        self.check_finite(value)
        return Update("batch", td_target=float(target), loss=value)

    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:
        current = {"q": tuple(map(float, self.forward("q", obs)))} if obs is not None else {}
        table = self.forward_every_state("q")  # None on continuous worlds
        if table is None:
            return AgentView(current=current)
        return AgentView(current=current, q_table=table, values=table.max(axis=1), greedy=table.argmax(axis=1))
