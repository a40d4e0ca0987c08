"""Policy iteration (Howard 1960; Sutton & Barto, section 4.3): evaluate, improve, until the policy is stable.

    evaluate:  V(s) ← Σ_a π(a|s) Σ_{s'} p(s'|s, a) [r + γ V(s')]    (sweeps, until Δ ≤ θ)
    improve:   π(s) ← every a that maximises Σ_{s'} p(s'|s, a) [r + γ V(s')], equally likely

The policy starts equiprobable random. One sweep is one training step (see
:mod:`rlplay.core.agents.planning`); the step after the sweep whose Δ falls to θ is the policy
update, and the press of a key (``u`` in the playground) makes one at once, like REINFORCEjs's
"policy update". An update after converged evaluation that changes no state ends it: the
policy is stable, hence optimal. Each evaluation starts from the values of the one before.
With ``eval_sweeps`` > 0 evaluation stops after that many sweeps (modified policy iteration).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from rlplay.core.agents.base import Transition, Update, World
from rlplay.core.agents.planning import PlanningConfig, greedy_policy
from rlplay.core.agents.policy_evaluation import PolicyEvaluation
from rlplay.core.params import hp


@dataclass(frozen=True)
class PolicyIterationConfig(PlanningConfig):
    """Settings of policy iteration."""

    eval_sweeps: int = hp(0, "A policy update after at most this many evaluation sweeps; 0: only once Δ ≤ θ. "
                             "A few is modified policy iteration (section 4.6): far fewer sweeps where γ = 1 "
                             "makes evaluating a random policy slow.", low=0)


class PolicyIteration(PolicyEvaluation):
    algo = "policy-iteration"
    Config = PolicyIterationConfig
    summary = "model-based: evaluate the policy sweep by sweep, make it greedy, repeat until stable"
    update_rule = "V(s) ← Σ_a π(a|s) Σ_s' p(s'|s,a)[r + γV(s')];  then π(s) ← argmax_a Σ_s' p(s'|s,a)[r + γV(s')]"

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        self.improvements = 0  # policy updates made
        self.evaluated = 0  # sweeps since the last policy update
        self.stable = False  # an update after converged evaluation changed nothing: π is optimal

    def learn(self, t: Transition) -> Update:
        if self.stable:
            return Update("sweep", note=f"policy stable after {self.improvements} policy updates; no update")
        cap = self.config.eval_sweeps
        if self.converged or (cap and self.evaluated >= cap):
            return self.policy_update()
        self.evaluated += 1
        return self.sweep_update(t)

    def policy_update(self) -> Update:
        """Make π greedy for the values so far (every tied best action kept), now."""
        new = greedy_policy(self.backup(self.v))
        changed = int(np.any(np.abs(new - self.pi) > 1e-12, axis=1).sum())
        self.pi = new
        self.improvements += 1
        self.evaluated = 0
        if changed == 0 and self.converged:
            self.stable = True
            return Update("improve", note=f"policy update {self.improvements}: no state changed, the policy is stable")
        if changed:
            self.last_delta = float("inf")  # a new policy: evaluate it
        return Update("improve", note=f"policy update {self.improvements}: {changed} states changed" +
                      ("; evaluating it" if changed else " (evaluation has not converged yet)"))

    def shown_policy(self) -> np.ndarray:
        return self.pi.copy()

    def greedy(self, obs: Any) -> int:
        return int(np.argmax(self.pi[obs]))

    def stats(self) -> dict[str, Any]:
        return {**super().stats(), "policy updates": self.improvements, "stable": self.stable}

    def state_dict(self) -> dict[str, Any]:
        return {**super().state_dict(), "improvements": self.improvements, "stable": self.stable, "evaluated": self.evaluated}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        super().load_state_dict(state)
        self.improvements, self.stable = int(state.get("improvements", 0)), bool(state.get("stable", False))
        self.evaluated = int(state.get("evaluated", 0))
