"""The optimum solver as it was before it was vectorised (every sweep in full, the step-limited
best return by all ``horizon`` backups): the oracle ``rlplay.core.optimum.solve`` must match bit
for bit, and the reference ``benchmarks/optimum_speed.py`` times it against."""

from __future__ import annotations

from typing import Callable

import numpy as np

from rlplay.core.optimum import MAX_SWEEPS, THETA, TIE, Model, Optimum


class OutcomeRows:
    """The model as parallel arrays, one entry per outcome: (s, a) index, p, s', r, 1 − terminated."""

    def __init__(self, model: Model) -> None:
        self.n_states, self.n_actions = len(model), len(model[0])
        rows = [(s * self.n_actions + a, p, s2, r, 0.0 if done else 1.0)
                for s in range(self.n_states) for a in range(self.n_actions) for p, s2, r, done in model[s][a]]
        sa, p, s2, r, live = zip(*rows)
        self.sa = np.array(sa, dtype=np.int64)
        self.p = np.array(p, dtype=np.float64)
        self.next = np.array(s2, dtype=np.int64)
        self.reward = np.array(r, dtype=np.float64)
        self.live = np.array(live, dtype=np.float64)
        self.expected_reward = self._sum(self.p * self.reward)

    def _sum(self, per_outcome: np.ndarray) -> np.ndarray:
        return np.bincount(self.sa, weights=per_outcome, minlength=self.n_states * self.n_actions).reshape(
            self.n_states, self.n_actions)

    def backup(self, v: np.ndarray, gamma: float) -> np.ndarray:
        return self.expected_reward + gamma * self._sum(self.p * self.live * v[self.next])


def solve_reference(model: Model, start: np.ndarray, gamma: float, horizon: int,
                    stop: Callable[[], bool] | None = None) -> Optimum | None:
    m = OutcomeRows(model)
    start = np.array(start, dtype=np.float64)
    where = reachable(m, start)
    v = np.zeros(m.n_states)
    converged = False
    for _ in range(MAX_SWEEPS):
        if stop is not None and stop():
            return None
        q = m.backup(v, gamma)
        new = q.max(axis=1)
        converged = not where.any() or float(np.max(np.abs(new - v)[where])) <= THETA
        v = new
        if converged:
            break
    q = m.backup(v, gamma)
    optimal = q >= q.max(axis=1, keepdims=True) - TIE * np.maximum(1.0, np.abs(q.max(axis=1, keepdims=True)))
    left = np.zeros(m.n_states)
    for _ in range(horizon):
        left = m.backup(left, 1.0).max(axis=1)
    values = q.max(axis=1)
    return Optimum(gamma=gamma, values=values, q=q, optimal=optimal, reachable=where, start=start,
                   horizon=horizon, best_return=float(start @ left), converged=converged)


def reachable(m: OutcomeRows, start: np.ndarray) -> np.ndarray:
    seen = np.zeros(m.n_states, dtype=bool)
    seen[start > 0] = True
    going = (m.p > 0) & (m.live > 0)
    src, dst = m.sa[going] // m.n_actions, m.next[going]
    while True:
        grown = seen.copy()
        grown[dst[seen[src]]] = True
        if np.array_equal(grown, seen):
            return seen
        seen = grown
