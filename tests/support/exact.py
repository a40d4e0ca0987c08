"""Exact expected returns within a step limit, computed from a world's transition model.

A grid world's model is ``P[s][a] = [(p, s', r, terminated), ...]`` (``env.unwrapped.P``). With
a step limit of H steps, the expected return is found by backward recursion over the steps left,
k = 1 … H, with no sampling::

    Q_k(s, a) = Σ p [r + γ V_{k-1}(s') (1 − terminated)],   V_0 = 0

A fixed policy gives ``V_k(s) = Σ_a π(a|s) Q_k(s, a)``; the best any policy can do gives
``V_k(s) = max_a Q_k(s, a)``. The best policy within a step limit may change with the steps left
(on slippery ice, with few steps left it pays to take risks), so no stationary policy need reach
the optimum. Returns are undiscounted by default (γ = 1), the way the reward plot shows them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rlplay.core.optimum import Model


@dataclass(frozen=True)
class DenseModel:
    """A model as arrays: expected reward ``reward[s, a]`` and ``going_on[s, a, s']``.

    ``going_on[s, a, s']`` is the probability of moving to s' without the episode ending there,
    so the value of what comes next is ``going_on @ V``.
    """

    reward: np.ndarray  # states × actions
    going_on: np.ndarray  # states × actions × states

    @property
    def n_states(self) -> int:
        return self.reward.shape[0]

    @property
    def n_actions(self) -> int:
        return self.reward.shape[1]


def dense(model: Model) -> DenseModel:
    """The model ``P[s][a]`` as arrays; states are 0 … n − 1 and every state has the same actions."""
    n_s = len(model)
    n_a = len(model[0])
    reward = np.zeros((n_s, n_a))
    going_on = np.zeros((n_s, n_a, n_s))
    for s in range(n_s):
        for a in range(n_a):
            for p, s2, r, terminated in model[s][a]:
                reward[s, a] += p * r
                if not terminated:
                    going_on[s, a, s2] += p
    return DenseModel(reward, going_on)


def _as_dense(model: Model | DenseModel) -> DenseModel:
    return model if isinstance(model, DenseModel) else dense(model)


def _as_probabilities(policy: np.ndarray, m: DenseModel) -> np.ndarray:
    """A policy as π[s, a]: given either one action per state or the probabilities themselves."""
    policy = np.asarray(policy)
    if policy.ndim == 1:
        if policy.shape != (m.n_states,):
            raise ValueError(f"expected one action for each of {m.n_states} states, got {policy.shape[0]}")
        probs = np.zeros((m.n_states, m.n_actions))
        probs[np.arange(m.n_states), policy.astype(np.int64)] = 1.0
        return probs
    if policy.shape != (m.n_states, m.n_actions):
        raise ValueError(f"expected action probabilities of shape {(m.n_states, m.n_actions)}, got {policy.shape}")
    return policy.astype(np.float64)


def policy_value(model: Model | DenseModel, policy: np.ndarray, horizon: int, gamma: float = 1.0) -> np.ndarray:
    """Expected return from each state within ``horizon`` steps of a stationary policy, exactly.

    ``policy`` is one action per state (a greedy policy) or action probabilities π[s, a].
    """
    m = _as_dense(model)
    probs = _as_probabilities(policy, m)
    # Under a fixed policy the recursion is a Markov chain with a reward per state.
    reward = (probs * m.reward).sum(axis=1)
    going_on = np.einsum("sa,sat->st", probs, m.going_on)
    v = np.zeros(m.n_states)
    for _ in range(horizon):
        v = reward + gamma * going_on @ v
    return v


@dataclass(frozen=True)
class HorizonValues:
    """The best expected return within a step limit, and the policy that gets it.

    ``policy[k - 1, s]`` is the best action in state s with k steps left (ties: the lowest action).
    """

    values: np.ndarray  # per state, with the full horizon left
    policy: np.ndarray  # horizon × states

    @property
    def changes_with_steps_left(self) -> bool:
        """Whether the best action in some state depends on how many steps are left."""
        return bool(np.any(self.policy != self.policy[-1])) if len(self.policy) else False


def optimum(model: Model | DenseModel, horizon: int, gamma: float = 1.0) -> HorizonValues:
    """The best any policy can do within ``horizon`` steps: backward induction over the steps left."""
    m = _as_dense(model)
    v = np.zeros(m.n_states)
    policy = np.zeros((horizon, m.n_states), dtype=np.int64)
    for k in range(horizon):
        q = m.reward + gamma * m.going_on @ v
        policy[k] = q.argmax(axis=1)
        v = q.max(axis=1)
    return HorizonValues(values=v, policy=policy)

