"""Advantage actor-critic (A2C, Mnih et al. 2016) with n-step or GAE(λ) advantages.

Every ``n_steps`` transitions (across episode ends) the agent learns from what it gathered:

    δ_t = r_t + γ (1 − terminated_t) V(s'_t) − V(s_t)
    A_t = δ_t + γ λ (1 − done_t) A_{t+1}                       (GAE; λ = 1: n-step returns)
    loss = −mean[ log π(a_t|s_t) A_t ] + value_coef · mean[ (A_t + V(s_t) − V_θ(s_t))² ] − entropy_coef · mean[ H ]

The actor (policy) and the critic (V) are two networks with one optimiser. A time-limit cut
(truncated) still bootstraps from V(s'): only a real end (terminated) has value 0 after it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rlplay.core.agents.base import Transition, Update, World
from rlplay.core.agents.deep import DeepConfig, PolicyAgent
from rlplay.core.params import hp


@dataclass(frozen=True)
class ActorCriticConfig(DeepConfig):
    """Settings of advantage actor-critic."""

    lr: float = hp(1e-3, "Learning rate of the Adam optimiser (actor and critic).", low=0.0, low_open=True, search=(1e-5, 1e-1), log=True)
    n_steps: int = hp(16, "Transitions gathered per update.", low=1, high=100_000)
    gae_lambda: float = hp(0.95, "GAE λ: 1 gives plain n-step returns, smaller trades variance for bias.", low=0.0, high=1.0)
    value_coef: float = hp(0.5, "Weight of the critic's squared error in the loss.", low=0.0)
    entropy_coef: float = hp(0.0, "Weight of the entropy bonus that keeps the policy exploring.", low=0.0)
    normalize_advantage: bool = hp(False, "Standardise the advantages of each update to mean 0, std 1.")
    max_grad_norm: float = hp(0.5, "Clip the gradient's norm to this (0: no clipping).", low=0.0)


class ActorCritic(PolicyAgent):
    algo = "actor-critic"
    Config = ActorCriticConfig
    summary = "advantage actor-critic: n-step or GAE(λ) advantages from a learned critic"
    update_rule = "θ ← θ + lr ∇ log π(a|s) A, A from δ = r + γ V(s') − V(s); V fits the returns"
    trace_every = 8  # its updates are small and many

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed, with_value=True)
        self.rollout: list[tuple[Any, int, float, Any, bool, bool]] = []  # (s, a, r, s', terminated, done)

    def learn(self, t: Transition) -> Update:
        stored = self.gather(t)
        if stored is not None:
            return stored
        loss = self._update()
        return Update("batch", loss=loss, note=f"actor-critic update over {self.config.n_steps} steps")

    def gather(self, t: Transition) -> Update | None:
        """Keep ``t`` in the rollout: an Update saying so, or None once the rollout is full (time to learn)."""
        self.steps += 1
        raw = self.codec.raw
        self.rollout.append((raw(t.obs), t.action, t.reward, raw(t.next_obs), t.terminated, t.terminated or t.truncated))
        if len(self.rollout) < self.config.n_steps:
            return Update("stored", note=f"{len(self.rollout)} of {self.config.n_steps} rollout steps gathered")
        return None

    def take_rollout(self) -> tuple[Any, Any, tuple, tuple, tuple, tuple]:
        """The rollout, emptied: (states, next states) as network input, then actions, rewards, terminated, done."""
        obs, actions, rewards, next_obs, terminated, done = zip(*self.rollout)
        self.rollout = []
        return self.codec.batch(np.asarray(obs)), self.codec.batch(np.asarray(next_obs)), actions, rewards, terminated, done

    def _update(self) -> float:
        import torch

        from rlplay.core.agents import _torch

        cfg = self.config
        x, x2, actions, rewards, terminated, done = self.take_rollout()
        values = self.networks["critic"](x).squeeze(1)
        with torch.no_grad():
            next_values = self.networks["critic"](x2).squeeze(1).numpy()
        advantages = gae(np.asarray(rewards, dtype=np.float64), values.detach().numpy().astype(np.float64),
                         next_values.astype(np.float64), np.asarray(terminated), np.asarray(done), cfg.gamma, cfg.gae_lambda)
        adv = torch.as_tensor(advantages, dtype=torch.float32)
        returns = adv + values.detach()
        if cfg.normalize_advantage and len(adv) > 1:
            adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        a = torch.as_tensor(actions, dtype=torch.int64)
        logp, entropy = _torch.log_probs_and_entropy(self.networks["policy"](x), a)
        loss = self.descend(-(logp * adv).mean(), torch.nn.functional.mse_loss(values, returns), entropy)
        self.trace_update(self.data_stats(advantages, values.detach().numpy(), returns.numpy()), kl_from=(x, a, logp.detach()))
        return loss


def gae(rewards: np.ndarray, values: np.ndarray, next_values: np.ndarray, terminated: np.ndarray,
        done: np.ndarray, gamma: float, lam: float) -> np.ndarray:
    """Generalised advantage estimates over a rollout that may cross episode ends.

    ``terminated`` zeroes the bootstrap (a real end); ``done`` (terminated or truncated) stops the
    advantage from flowing back across an episode boundary.
    """
    deltas = rewards + gamma * (1.0 - terminated) * next_values - values
    out = np.zeros_like(deltas)
    # The recursion in Python floats: float64 arithmetic as numpy's scalars do it, at a tenth of their cost.
    running, kept = 0.0, (gamma * lam * (1.0 - np.asarray(done, dtype=np.float64))).tolist()
    for i, delta in zip(range(len(deltas) - 1, -1, -1), deltas[::-1].tolist()):
        running = delta + kept[i] * running
        out[i] = running
    return out
