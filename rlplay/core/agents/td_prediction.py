"""n-step TD prediction (Sutton & Barto, sections 6.1 and 7.1): V of a fixed policy, the random one.

    G ← R_{τ+1} + γ R_{τ+2} + … + γ^{n−1} R_{τ+n} + γ^n V(S_{τ+n})     (the sum stops at the episode's end)
    V(S_τ) ← V(S_τ) + α [G − V(S_τ)]

n = 1 is TD(0); an n longer than any episode is constant-α Monte Carlo (``mc-prediction``). The
agent acts by the equiprobable random policy and never changes it. With ``batch = true`` it keeps
every episode seen and, after each, sweeps them all with the increments summed, until V stops
moving (batch updating, Figure 6.2 right). Where the world has a model, the RMS error of V
against the policy's exact values (a linear solve of the model) is in the view's stats.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from rlplay.core.agents.base import Agent, AgentView, Transition, Update, World
from rlplay.core.params import hp

BATCH_TOLERANCE = 1e-3  # batch updating stops when a sweep's increments sum to less than this
BATCH_SWEEPS = 100_000


@dataclass(frozen=True)
class PredictionConfig:
    alpha: float = hp(0.1, "Step size α of the value update.", low=0.0, low_open=True, high=1.0)
    gamma: float = hp(1.0, "Discount factor γ.", low=0.0, high=1.0)
    v_init: float = hp(0.0, "Initial V(s) of every non-terminal state (Example 6.2: 0.5).", live=False)
    batch: bool = hp(False, "Batch updating: after every episode, sweep all episodes so far until V converges.", live=False)


@dataclass(frozen=True)
class NStepConfig(PredictionConfig):
    n: int = hp(1, "Steps before bootstrapping: 1 is TD(0).", type=int, low=1, live=False)


def exact_values(model: Mapping, n_states: int, n_actions: int, gamma: float) -> np.ndarray:
    """V of the equiprobable random policy: one linear solve of the model (terminal outcomes add no value)."""
    P, r = np.zeros((n_states, n_states)), np.zeros(n_states)
    for s in range(n_states):
        for a in range(n_actions):
            for p, s2, reward, done in model[s][a]:
                r[s] += p * reward / n_actions
                if not done:
                    P[s, s2] += p / n_actions
    return np.linalg.solve(np.eye(n_states) - gamma * P, r)


class TDPrediction(Agent):
    algo = "td-prediction"
    Config = NStepConfig
    summary = "prediction: n-step TD estimate of V for the random policy (n = 1: TD(0))"
    update_rule = "V(S_τ) ← V(S_τ) + α[R_{τ+1} + … + γ^{n−1}R_{τ+n} + γ^n V(S_{τ+n}) − V(S_τ)]"

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        if world.n_states is None:
            raise ValueError(f"{self.algo} needs a discrete observation space")
        n_s, self.n_actions = world.n_states, world.n_actions
        self.terminal = np.zeros(n_s, dtype=bool)
        self.exact = None
        if world.model is not None:
            self.terminal = np.array([all(done and s2 == s for a in range(self.n_actions) for _, s2, _, done in world.model[s][a])
                                      for s in range(n_s)])
            self.exact = exact_values(world.model, n_s, self.n_actions, config.gamma)
        self.v = [0.0 if self.terminal[s] else float(config.v_init) for s in range(n_s)]
        self.states: list[int] = []
        self.rewards: list[float] = []
        self.episodes: list[tuple[list[int], list[float], float]] = []  # batch updating's data

    @property
    def horizon(self) -> int:
        return self.config.n

    def act(self, obs: Any) -> int:
        return int(self.rng.integers(self.n_actions))

    def greedy(self, obs: Any) -> int:
        return self.act(obs)  # the policy is fixed: evaluating it is running it

    def n_step_return(self, states: list[int], rewards: list[float], tau: int, end: int | None, tail: float,
                      v: Sequence[float]) -> float:
        """G for S_τ: n rewards then V(S_{τ+n}), or the rewards to the end (``end``) and then ``tail``."""
        gamma, n = self.config.gamma, self.horizon
        stop = tau + n if end is None else min(tau + n, end)
        g = sum(gamma ** (k - tau) * rewards[k] for k in range(tau, stop))
        if end is None or tau + n < end:
            return g + gamma ** n * v[states[tau + n]]
        return g + gamma ** (end - tau) * tail

    def learn(self, t: Transition) -> Update:
        self.states.append(t.obs)
        self.rewards.append(t.reward)
        done = t.terminated or t.truncated
        if self.config.batch:
            if done:
                self.episodes.append((self.states, self.rewards, 0.0 if t.terminated else self.v[t.next_obs]))
                self.states, self.rewards = [], []
                return Update("batch", note=f"{self._batch()} sweeps over {len(self.episodes)} episodes")
            return Update("stored")
        alpha, last = self.config.alpha, len(self.states) - 1
        if not done:
            tau = last - self.horizon + 1
            if tau < 0:
                return Update("stored", note=f"{-tau} more steps before the first update")
            states = self.states + [t.next_obs]
            return self._move(tau, self.n_step_return(states, self.rewards, tau, None, 0.0, self.v), alpha)
        tail = 0.0 if t.terminated else self.v[t.next_obs]
        update = Update("stored")
        for tau in range(max(0, last - self.horizon + 1), last + 1):
            update = self._move(tau, self.n_step_return(self.states, self.rewards, tau, last + 1, tail, self.v), alpha)
        self.states, self.rewards = [], []
        return update

    def _move(self, tau: int, target: float, alpha: float) -> Update:
        s = self.states[tau]
        before = self.v[s]
        self.v[s] = before + alpha * (target - before)
        return Update("td", target, target - before, before, self.v[s], note=f"V(state {s})")

    def _batch(self) -> int:
        """Sweep every stored episode with V fixed, add the increments up, apply; until they are tiny."""
        alpha, v = self.config.alpha, np.array(self.v)
        for sweep in range(1, BATCH_SWEEPS + 1):
            change = np.zeros_like(v)
            for states, rewards, tail in self.episodes:
                end = len(states)
                for tau in range(end):
                    change[states[tau]] += alpha * (self.n_step_return(states, rewards, tau, end, tail, v) - v[states[tau]])
            v += change
            if np.abs(change).sum() < BATCH_TOLERANCE:
                break
        self.v = v.tolist()
        return sweep

    def rms_error(self) -> float | None:
        if self.exact is None:
            return None
        live = ~self.terminal
        return float(np.sqrt(np.mean((np.array(self.v)[live] - self.exact[live]) ** 2)))

    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:
        values = np.array(self.v, dtype=np.float64)
        stats = {"rms_error": self.rms_error(), "exact": tuple(self.exact.tolist())} if self.exact is not None else {}
        return AgentView(current={"value": self.v[obs]} if obs is not None else {}, values=values, stats=stats)

    def state_dict(self) -> dict[str, Any]:
        return {"values": np.array(self.v, dtype=np.float64)}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        v = np.asarray(state["values"], dtype=np.float64)
        if v.shape != (len(self.v),):
            raise ValueError(f"the saved values are for {v.shape[0]} states; this world has {len(self.v)}")
        self.v = v.tolist()


class MCPrediction(TDPrediction):
    algo = "mc-prediction"
    Config = PredictionConfig
    summary = "prediction: constant-α Monte Carlo estimate of V for the random policy"
    update_rule = "V(S_t) ← V(S_t) + α[G_t − V(S_t)], at the episode's end"

    @property
    def horizon(self) -> int:
        return 10**9  # longer than any episode: the whole return, no bootstrapping
