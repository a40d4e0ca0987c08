"""REINFORCE with a softmax policy linear in one-hot features (Sutton & Barto, section 13.3–13.4;
Figures 13.1, 13.2), with or without a learned state-value baseline.

    π(a|s, θ) = exp h(s, a) / Σ_b exp h(s, b),   h(s, a) = θ[s, a]
    after each episode, for t = 0, 1, …:  δ = G_t − b(S_t)
        w ← w + α_w δ ∇v̂(S_t, w)                 (with the baseline: v̂(s, w) = w[s])
        θ ← θ + α γ^t δ ∇ ln π(A_t|S_t, θ),      ∇ ln π = one-hot(A_t) − π(·|S_t)

θ is updated step by step through the episode, as the book's pseudocode does. In the short
corridor every state is the one observation, so θ has two numbers: the book's x(s, right) = [1, 0],
x(s, left) = [0, 1]. It starts where π(right) = ``init_right`` (0.05 in the figures).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from rlplay.core.agents.base import Agent, AgentView, Transition, Update, World
from rlplay.core.params import hp


@dataclass(frozen=True)
class LinearReinforceConfig:
    """Settings of REINFORCE with a linear softmax policy."""

    alpha: float = hp(2**-13, "Step size α of the policy's parameters θ.", low=0.0, low_open=True, high=10.0)
    gamma: float = hp(1.0, "Discount factor γ.", low=0.0, high=1.0)
    baseline: bool = hp(False, "Subtract a learned state value v̂(s, w) from the returns.", live=False)
    alpha_w: float = hp(2**-6, "Step size α_w of the baseline's weights w.", low=0.0, low_open=True, high=10.0)
    init_right: float = hp(0.05, "π(last action) at the start, in every state (two actions: the chance of going right).", low=0.0, low_open=True, high=1.0, live=False)


class LinearReinforce(Agent):
    algo = "reinforce-linear"
    Config = LinearReinforceConfig
    summary = "REINFORCE: Monte-Carlo policy gradient, linear softmax policy (numpy)"
    update_rule = "θ ← θ + α γ^t (G_t − b(s_t)) ∇ln π(a_t|s_t), after each episode"

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        if world.n_states is None:
            raise ValueError("reinforce-linear needs a discrete observation space")
        n = world.n_actions
        self.theta = np.zeros((world.n_states, n))
        if n > 1 and config.init_right < 1.0:  # h(last) − h(others) = log-odds of init_right against each
            self.theta[:, -1] = np.log(config.init_right * (n - 1) / (1.0 - config.init_right))
        self.w = np.zeros(world.n_states)
        self.episode: list[tuple[int, int, float]] = []  # (S_t, A_t, R_{t+1})

    def probs(self, s: int) -> np.ndarray:
        h = self.theta[s]
        e = np.exp(h - h.max())
        return e / e.sum()

    def sample(self, obs: Any, rng: np.random.Generator) -> int:
        p = self.probs(int(obs))
        return int(min(np.searchsorted(np.cumsum(p), rng.random(), side="right"), len(p) - 1))

    def act(self, obs: Any) -> int:
        return self.sample(obs, self.rng)

    def greedy(self, obs: Any) -> int:
        return int(np.argmax(self.theta[int(obs)]))

    def learn(self, t: Transition) -> Update:
        self.episode.append((int(t.obs), t.action, t.reward))
        if not (t.terminated or t.truncated):
            return Update("stored", note=f"step {len(self.episode)} remembered; learning at the episode's end")
        cfg = self.config
        g = self.w[int(t.next_obs)] if t.truncated and cfg.baseline else 0.0
        returns = []
        for _, _, r in reversed(self.episode):
            g = r + cfg.gamma * g
            returns.append(g)
        returns.reverse()
        discount = 1.0
        for (s, a, _), g in zip(self.episode, returns):
            delta = g - self.w[s] if cfg.baseline else g
            if cfg.baseline:
                self.w[s] += cfg.alpha_w * delta
            grad = -self.probs(s)
            grad[a] += 1.0
            self.theta[s] += cfg.alpha * discount * delta * grad
            discount *= cfg.gamma
        steps, self.episode = len(self.episode), []
        return Update("episode", td_target=returns[0], note=f"{steps} policy-gradient steps; return {returns[0]:g}")

    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:
        policy = np.array([self.probs(s) for s in range(len(self.theta))])
        s = int(obs) if obs is not None else 0
        current = {"probs": tuple(policy[s])}
        if self.config.baseline:
            current["value"] = float(self.w[s])
        return AgentView(current=current, policy=policy, values=self.w.copy() if self.config.baseline else None,
                         greedy=policy.argmax(axis=1))

    def state_dict(self) -> dict[str, Any]:
        return {"theta": self.theta.copy(), "baseline_w": self.w.copy()}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        theta, w = np.asarray(state["theta"], dtype=np.float64), np.asarray(state["baseline_w"], dtype=np.float64)
        if theta.shape != self.theta.shape or w.shape != self.w.shape:
            raise ValueError(f"the saved policy is {theta.shape}; this world needs {self.theta.shape}")
        self.theta, self.w = theta.copy(), w.copy()
