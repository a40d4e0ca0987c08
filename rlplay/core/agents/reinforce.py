"""REINFORCE (Williams 1992): Monte-Carlo policy gradient with a softmax policy network.

    G_t = r_t + γ r_{t+1} + γ² r_{t+2} + …          (the discounted return from step t)
    loss = −mean_t[ log π(a_t|s_t) (G_t − b(s_t)) ] − entropy_coef · mean_t[ H(π(·|s_t)) ]

The agent acts by sampling its policy, remembers the episode, and learns once it ends (or once
every ``batch_episodes`` episodes). The optional baseline b(s) is a learned value network, fitted to
the returns; it does not change the gradient's direction on average, only its noise. An episode
cut by a time limit (truncated) ends its returns with the baseline's V(s') where there is one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rlplay.core.agents.base import Transition, Update, World
from rlplay.core.agents.deep import DeepConfig, PolicyAgent
from rlplay.core.params import hp


@dataclass(frozen=True)
class ReinforceConfig(DeepConfig):
    """Settings of REINFORCE."""

    lr: float = hp(2e-3, "Learning rate of the Adam optimiser (policy and baseline).", low=0.0, low_open=True, search=(1e-5, 1e-1), log=True)
    baseline: bool = hp(True, "Learn a state-value baseline b(s) and subtract it from the returns.", live=False)
    value_coef: float = hp(0.5, "Weight of the baseline's squared error in the loss.", low=0.0)
    normalize_returns: bool = hp(True, "Standardise the returns (less the baseline) of each update to mean 0, std 1.")
    entropy_coef: float = hp(0.0, "Weight of the entropy bonus that keeps the policy exploring.", low=0.0)
    batch_episodes: int = hp(1, "Episodes per update.", low=1, high=1000)
    max_grad_norm: float = hp(0.0, "Clip the gradient's norm to this (0: no clipping).", low=0.0)


class Reinforce(PolicyAgent):
    algo = "reinforce"
    Config = ReinforceConfig
    summary = "Monte-Carlo policy gradient with an optional learned baseline"
    update_rule = "θ ← θ + lr ∇ Σ_t log π(a_t|s_t) (G_t − b(s_t)), G_t the return from t"

    value_name = "baseline"
    trace_every = 16  # a traced update measures KL in a pass of its own: 1 in 4 took 1.4% of the training, 1 in 16 0.6%

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed, with_value=config.baseline)
        self.obs: list[Any] = []
        self.actions: list[int] = []
        self.returns: list[float] = []  # discounted returns of the finished episodes not yet learned from
        self.rewards: list[float] = []  # rewards of the episode under way
        self.episodes_held = 0

    def learn(self, t: Transition) -> Update:
        self.steps += 1
        self.obs.append(self.codec.raw(t.obs))
        self.actions.append(t.action)
        self.rewards.append(t.reward)
        if not (t.terminated or t.truncated):
            return Update("stored", note=f"step {len(self.rewards)} of the episode remembered; learning at its end")
        tail = self.state_value(t.next_obs) if t.truncated and self.config.baseline else 0.0
        self.returns += discounted(self.rewards, self.config.gamma, tail or 0.0)
        self.rewards = []
        self.episodes_held += 1
        if self.episodes_held < self.config.batch_episodes:
            return Update("stored", note=f"{self.episodes_held} of {self.config.batch_episodes} episodes gathered")
        loss = self._update()
        return Update("episode", loss=loss, note=f"policy gradient over {self.last_stats['samples']} steps")

    def _update(self) -> float:
        import torch

        from rlplay.core.agents import _torch

        cfg = self.config
        x = self.codec.batch(np.asarray(self.obs))
        actions = torch.as_tensor(self.actions, dtype=torch.int64)
        returns = torch.as_tensor(self.returns, dtype=torch.float32)
        logp, entropy = _torch.log_probs_and_entropy(self.networks["policy"](x), actions)
        advantage = returns
        value_loss = torch.zeros(())
        values = None
        if cfg.baseline:
            values = self.networks["baseline"](x).squeeze(1)
            value_loss = torch.nn.functional.mse_loss(values, returns)
            advantage = returns - values.detach()
        raw_advantage = advantage.numpy()
        if cfg.normalize_returns and len(advantage) > 1:
            advantage = (advantage - advantage.mean()) / (advantage.std() + 1e-8)
        loss = self.descend(-(logp * advantage).mean(), value_loss, entropy, samples=len(self.returns))
        data = self.data_stats(raw_advantage, None if values is None else values.detach().numpy(), returns.numpy())
        self.trace_update(data, kl_from=(x, actions, logp.detach()))
        self.obs, self.actions, self.returns, self.episodes_held = [], [], [], 0
        return loss


def discounted(rewards: list[float], gamma: float, tail: float = 0.0) -> list[float]:
    """G_t for every step of an episode, back to front; ``tail`` is the value after the last step."""
    out, g = [0.0] * len(rewards), tail
    for i in range(len(rewards) - 1, -1, -1):
        g = rewards[i] + gamma * g
        out[i] = g
    return out
