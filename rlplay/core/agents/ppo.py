"""Proximal policy optimisation (PPO, Schulman et al. 2017) with the clipped surrogate and GAE(λ).

Every ``n_steps`` transitions (across episode ends) the agent stops acting and learns from what
it gathered, as CleanRL's ppo.py does, here with one env:

    δ_t = r_t + γ (1 − terminated_t) V_old(s'_t) − V_old(s_t)
    A_t = δ_t + γ λ (1 − done_t) A_{t+1}                       (GAE(λ), computed once per rollout)
    R_t = A_t + V_old(s_t)                                      (the critic's target)
    ρ_t = π(a_t|s_t) / π_old(a_t|s_t)                           (π_old: the policy that acted)
    L = −mean[ min(ρ_t A_t, clip(ρ_t, 1 − ε, 1 + ε) A_t) ] + value_coef · mean[ (V(s_t) − R_t)² ] − entropy_coef · mean[ H ]

then ``n_epochs`` passes over the rollout in shuffled minibatches of ``minibatch_size``, one
gradient step on L each. The clip takes away any gain from moving ρ beyond [1 − ε, 1 + ε], so
many steps on the same data cannot push the policy far from the one that gathered it. As in
actor-critic, a time-limit cut (truncated) still bootstraps from V(s'): only a real end
(terminated) has value 0 after it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from rlplay.core.agents.actor_critic import ActorCritic, gae
from rlplay.core.agents.base import Transition, Update, World
from rlplay.core.agents.deep import DeepConfig
from rlplay.core.params import hp


@dataclass(frozen=True)
class PPOConfig(DeepConfig):
    """Settings of PPO."""

    lr: float = hp(3e-4, "Learning rate of the Adam optimiser (policy and critic).", low=0.0, low_open=True, search=(1e-5, 1e-1), log=True)
    n_steps: int = hp(256, "Transitions gathered per update (the rollout).", low=1, high=100_000)
    n_epochs: int = hp(10, "Passes over each rollout, in shuffled minibatches.", low=1, high=1000)
    minibatch_size: int = hp(64, "Transitions per gradient step (the whole rollout if it has fewer).", low=1, high=100_000)
    clip_range: float = hp(0.2, "Clip ε: the probability ratio π/π_old counts only within [1 − ε, 1 + ε].", low=0.0, low_open=True, high=10.0)
    gae_lambda: float = hp(0.95, "GAE λ: 1 gives the rollout's full returns, smaller trades variance for bias.", low=0.0, high=1.0)
    value_coef: float = hp(0.5, "Weight of the critic's squared error in the loss.", low=0.0)
    entropy_coef: float = hp(0.0, "Weight of the entropy bonus that keeps the policy exploring.", low=0.0)
    normalize_advantage: bool = hp(True, "Standardise the advantages of each minibatch to mean 0, std 1.")
    max_grad_norm: float = hp(0.5, "Clip the gradient's norm to this (0: no clipping).", low=0.0)


class PPO(ActorCritic):  # its rollout is gathered as actor-critic's; the update differs
    trace_every = 1  # one update is many gradient steps: tracing each costs little beside them
    algo = "ppo"
    Config = PPOConfig
    summary = "proximal policy optimisation: clipped surrogate, GAE(λ), epochs of minibatches per rollout"
    update_rule: ClassVar[str] = ("L = −mean[min(ρA, clip(ρ, 1−ε, 1+ε)A)] + c_v·mean[(V(s) − R)²] − c_e·mean[H(π)],"
                                  "  ρ = π(a|s)/π_old(a|s),  A = GAE(γ, λ),  R = A + V_old(s)")

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        self.updates = 0
        self.minibatches = self.minibatch_rows = 0  # the last update's, for the inspector

    def learn(self, t: Transition) -> Update:
        stored = self.gather(t)
        if stored is not None:
            return stored
        loss = self._update()
        s, epochs, batches = self.last_stats, self.config.n_epochs, self.minibatches
        return Update("batch", loss=loss, note=(  # short lines: the inspector is narrow
            f"update {self.updates}: {epochs} epoch{'s' * (epochs != 1)} × {batches} minibatch{'es' * (batches != 1)}"
            f" of {self.minibatch_rows}\n"
            f"policy loss {s['policy_loss']:.3g}  value loss {s['value_loss']:.3g}\n"
            f"entropy {s['entropy']:.3f}  KL ≈ {s['approx_kl']:.2g}  clipped {s['clip_fraction']:.0%}"))

    def _update(self) -> float:
        import torch

        from rlplay.core.agents import _torch

        cfg = self.config
        x, x2, actions, rewards, terminated, done = self.take_rollout()
        a = torch.as_tensor(actions, dtype=torch.int64)
        policy, critic = self.networks["policy"], self.networks["critic"]
        with torch.no_grad():
            # The policy has not changed since it acted: its log π here is log π_old of the actions taken.
            old_logp, _ = _torch.log_probs_and_entropy(policy(x), a)
            values = critic(x).squeeze(1).numpy().astype(np.float64)
            next_values = critic(x2).squeeze(1).numpy().astype(np.float64)
        advantages = gae(np.asarray(rewards, dtype=np.float64), values, next_values, np.asarray(terminated, dtype=np.float64),
                         np.asarray(done, dtype=np.float64), cfg.gamma, cfg.gae_lambda)
        returns = advantages + values  # the critic's targets
        data = self.data_stats(advantages, values, returns)
        adv_all = torch.as_tensor(advantages, dtype=torch.float32)
        returns_all = torch.as_tensor(returns, dtype=torch.float32)

        n = len(actions)
        size = min(cfg.minibatch_size, n)
        sums = [0.0] * 4  # loss, policy loss, value loss, entropy: summed over minibatches
        ratios = []  # every gradient step's ρ, for the share clipped
        gradient_steps = 0
        rows = torch.index_select  # x[idx]'s rows, without tensor indexing's Python layers (6 a minibatch)
        for _ in range(cfg.n_epochs):
            order = self.rng.permutation(n)  # from the agent's seeded generator: reproducible
            for start in range(0, n, size):
                idx = torch.from_numpy(order[start:start + size])
                xb = rows(x, 0, idx)
                logp, entropy = _torch.log_probs_and_entropy(policy(xb), rows(a, 0, idx))
                ratio = torch.exp(logp - rows(old_logp, 0, idx))
                adv = rows(adv_all, 0, idx)
                if cfg.normalize_advantage and len(idx) > 1:
                    adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                policy_loss = clipped_surrogate(ratio, adv, cfg.clip_range)
                value_loss = torch.nn.functional.mse_loss(critic(xb).squeeze(1), rows(returns_all, 0, idx))
                loss = self.descend(policy_loss, value_loss, entropy)
                st = self.last_stats
                for i, value in enumerate((loss, st["policy_loss"], st["value_loss"], st["entropy"])):
                    sums[i] += value
                ratios.append(ratio.detach())
                gradient_steps += 1
        with torch.no_grad():
            clipped = float(((torch.cat(ratios) - 1.0).abs() > cfg.clip_range).float().sum())
        approx_kl = self.approx_kl(x, a, old_logp)  # how far the whole update moved the policy on this rollout
        self.updates += 1
        mean = [total / gradient_steps for total in sums]
        self.minibatches, self.minibatch_rows = -(-n // size), size
        # Means over the update's gradient steps; clip_fraction: the share of ratios outside [1 − ε, 1 + ε].
        self.last_stats = {"loss": float(mean[0]), "policy_loss": float(mean[1]), "value_loss": float(mean[2]),
                           "entropy": float(mean[3]), "approx_kl": approx_kl, "clip_fraction": clipped / (cfg.n_epochs * n),
                           "updates": self.updates}
        self.trace_update(data, approx_kl=approx_kl,
                          clip_fraction=self.last_stats["clip_fraction"])
        return float(mean[0])

    def extra_state(self) -> dict[str, Any]:
        return {"updates": self.updates}

    def load_extra_state(self, state: Any) -> None:
        self.updates = int(state.get("updates", 0))
        # Steps gathered by the policy just replaced: its log π is no longer π_old for them.
        self.rollout = []


def clipped_surrogate(ratio: Any, advantage: Any, clip_range: float) -> Any:
    """−mean[min(ρ A, clip(ρ, 1 − ε, 1 + ε) A)]: PPO's policy loss (a tensor)."""
    import torch

    return -torch.min(ratio * advantage, torch.clamp(ratio, 1.0 - clip_range, 1.0 + clip_range) * advantage).mean()
