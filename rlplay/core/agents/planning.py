"""What the dynamic-programming agents share (Sutton & Barto, chapter 4): sweeps over the model.

Policy evaluation, policy iteration and value iteration all back up every state from the world's
transition model ``P[s][a] = [(p, s', r, terminated), ...]``::

    q(s, a) = Σ_{s'} p(s'|s, a) [r + γ V(s') (1 − terminated)]

and differ only in how a state's new value comes from its q(s, ·): the policy's average
Σ_a π(a|s) q(s, a), or the best, max_a q(s, a). One sweep over every state is one training step,
so ``n`` shows one sweep and the inspector the sweep's largest value change Δ. Between sweeps the
agent acts in the world, so an episode goes on while the values spread.

A sweep is either two-array (every new value from the old ones: the sequence v_k of the book's
Figure 4.1) or in place (each new value used at once by the states after it, in state order:
usually fewer sweeps). Greedy policies keep every tied best action, each equally likely, as the
book's figures draw them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from rlplay.core.agents.base import Agent, AgentView, Transition, Update, World
from rlplay.core.params import hp

KEPT_SWEEPS = (1, 2, 3, 32)  # Figure 4.3's curves
TIE = 1e-9  # actions whose q is within TIE (relative) of the best count as tied for best


@dataclass(frozen=True)
class PlanningConfig:
    """Settings every sweep needs."""

    gamma: float = hp(1.0, "Discount factor γ for future rewards.", low=0.0, high=1.0)
    theta: float = hp(1e-10, "Converged when no state value changes by more than θ in a sweep.", low=0.0, low_open=True)
    in_place: bool = hp(False, "Sweep in place: each new value is used at once by the states after it (usually fewer sweeps).")


def greedy_policy(q: np.ndarray) -> np.ndarray:
    """π[s, a]: every action tied for the best q(s, ·) equally likely."""
    best = q.max(axis=1, keepdims=True)
    tied = q >= best - TIE * np.maximum(1.0, np.abs(best))
    return tied / tied.sum(axis=1, keepdims=True)


class Planner(Agent):
    """Sweeps over the model; subclasses say how a state's value comes from its q(s, ·)."""

    needs_model = True

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        if world.model is None or world.n_states is None:
            raise ValueError(f"{self.algo} needs the world's transition model")
        n_s, n_a = world.n_states, world.n_actions
        # The model as parallel arrays, one entry per outcome, grouped by state: index _sa = s·|A| + a.
        arrays = getattr(world.model, "outcome_arrays", None)  # a big model hands them over (car rental: 2M outcomes)
        if arrays is not None:
            self._sa, self._p, self._s2, self._r, done = arrays()
        else:
            rows = [(s, a, p, s2, r, float(done)) for s in range(n_s) for a in range(n_a) for p, s2, r, done in world.model[s][a]]
            self._sa = np.array([s * n_a + a for s, a, *_ in rows], dtype=np.int64)
            self._p = np.array([row[2] for row in rows])
            self._s2 = np.array([row[3] for row in rows], dtype=np.int64)
            self._r = np.array([row[4] for row in rows])
            done = np.array([row[5] for row in rows])
        self._live = 1.0 - done
        # A model that hands its arrays over is big and dense (car rental: 441 next states per (s, a)):
        # q = r̄ + γ P v as one matrix product, ~50× faster than the sum outcome by outcome (rounding aside).
        self._dense = None
        if arrays is not None and not done.any():
            self._dense = np.zeros((n_s * n_a, n_s))
            self._dense[self._sa, self._s2] = self._p  # one outcome per (s, a, s'): the model merges them
            self._expected = np.bincount(self._sa, weights=self._p * self._r, minlength=n_s * n_a)
        self._state_start = np.searchsorted(self._sa, np.arange(n_s + 1) * n_a)  # state s's outcomes: [start[s], start[s + 1])
        self.v = np.zeros(n_s)
        self.q = np.zeros((n_s, n_a))
        self.sweeps = 0
        self.last_delta = float("inf")
        self.kept: dict[int, np.ndarray] = {}  # V after the sweeps Figure 4.3 draws, for the views

    # --- what a subclass says ----------------------------------------------------------------
    def state_value(self, q: np.ndarray, states: slice | int) -> np.ndarray | float:
        """The new V of ``states`` from their rows of q (the policy's average, or the max)."""
        raise NotImplementedError

    def shown_policy(self) -> np.ndarray:
        """π[s, a] drawn as arrows: every action with probability > 0."""
        return greedy_policy(self.q)

    # --- sweeps --------------------------------------------------------------------------------
    def backup(self, v: np.ndarray, lo: int = 0, hi: int | None = None) -> np.ndarray:
        """q(s, ·) of the states lo … hi − 1 from the values ``v``."""
        n_a = self.world.n_actions
        hi = self.world.n_states if hi is None else hi
        a, b = self._state_start[lo], self._state_start[hi]
        if self._dense is not None:
            rows = slice(lo * n_a, hi * n_a)
            return (self._expected[rows] + self.config.gamma * (self._dense[rows] @ v)).reshape(hi - lo, n_a)
        contrib = self._p[a:b] * (self._r[a:b] + self.config.gamma * v[self._s2[a:b]] * self._live[a:b])
        q = np.bincount(self._sa[a:b] - lo * n_a, weights=contrib, minlength=(hi - lo) * n_a)
        return q.reshape(hi - lo, n_a)

    @property
    def converged(self) -> bool:
        return self.last_delta <= self.config.theta

    def sweep(self) -> float:
        """Back up every state once; returns Δ, the largest change of a value."""
        old = self.v.copy()
        if self.config.in_place:
            for s in range(self.world.n_states):
                self.q[s] = self.backup(self.v, s, s + 1)[0]
                self.v[s] = self.state_value(self.q, s)
        else:
            self.q = self.backup(self.v)
            self.v = np.asarray(self.state_value(self.q, slice(None)), dtype=np.float64)
        # q from the new values: what the greedy arrows and the Q-table show.
        self.q = self.backup(self.v)
        delta = float(np.max(np.abs(self.v - old))) if old.size else 0.0
        self.sweeps += 1
        self.last_delta = delta
        if self.sweeps in KEPT_SWEEPS:
            self.kept[self.sweeps] = self.v.copy()
        return delta

    def sweep_update(self, t: Transition) -> Update:
        """One sweep as a training step: V(s) before and after for the inspector, and Δ."""
        before = float(self.v[t.obs])
        delta = self.sweep()
        return Update("sweep", q_before=before, q_after=float(self.v[t.obs]),
                      note=f"sweep {self.sweeps}: max change Δ {delta:.3g}")

    # --- acting --------------------------------------------------------------------------------
    def sample(self, probs: np.ndarray) -> int:
        return int(min(np.searchsorted(np.cumsum(probs), self.rng.random() * probs.sum(), side="right"), len(probs) - 1))

    def greedy(self, obs: Any) -> int:
        return int(np.argmax(self.q[obs]))

    # --- display, save and load ----------------------------------------------------------------
    def stats(self) -> dict[str, Any]:
        return {"sweeps": self.sweeps, "delta": self.last_delta, "converged": self.converged,
                "kept": {k: tuple(v.tolist()) for k, v in self.kept.items()}}

    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:
        return AgentView(
            current={"q": tuple(map(float, self.q[obs]))} if obs is not None else {},
            q_table=self.q.copy(), values=self.v.copy(), greedy=self.q.argmax(axis=1),
            policy=self.shown_policy(), stats=self.stats(),
        )

    def state_dict(self) -> dict[str, Any]:
        return {"values": self.v.copy(), "q_table": self.q.copy(), "sweeps": self.sweeps, "last_delta": self.last_delta}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        v, q = np.asarray(state["values"], dtype=np.float64), np.asarray(state["q_table"], dtype=np.float64)
        if v.shape != self.v.shape or q.shape != self.q.shape:
            raise ValueError(f"the saved values cover {v.shape[0]} states; this world has {self.v.shape[0]}")
        self.v, self.q = v, q
        self.sweeps, self.last_delta = int(state["sweeps"]), float(state["last_delta"])
