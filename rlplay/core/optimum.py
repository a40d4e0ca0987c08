"""The exact optimum of a world with a transition model, and how far an agent's policy is from it.

For every world that exposes ``P[s][a] = [(p, s', r, terminated), ...]`` (the grid scenes,
gymnasium's toy-text worlds) :func:`solve` computes, once per world and γ:

* V* and Q* for the agent's γ, by value iteration to convergence over the states the agent can
  be in (:func:`reachable`): the yardstick for its values and its greedy policy;
* the best expected return from the start within the episode's step limit (the evaluation cap
  where there is none), undiscounted the way the reward plot shows returns, by backward
  induction over the steps left (the tests' oracle ``tests/support/exact.py`` does the same
  with dense arrays).

The model is kept sparse (one row per outcome), so a 120 × 120 maze costs milliseconds a sweep.
:func:`compare` says where a greedy policy is optimal and how far its values are from V*.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np

Model = Mapping[int, Mapping[int, Sequence[tuple[float, int, float, bool]]]]
THETA = 1e-10  # converged when no reachable value moves by more than this in a sweep
MAX_SWEEPS = 100_000
TIE = 1e-6  # an action within this (relative) of the best is optimal too


class SparseModel:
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
        """Q(s, a) = Σ p [r + γ V(s') (1 − terminated)], for every state and action at once."""
        return self.expected_reward + gamma * self._sum(self.p * self.live * v[self.next])


def reachable(m: SparseModel, start: np.ndarray) -> np.ndarray:
    """The states the agent can be in while acting: the start states and every s' some action can
    lead to without the episode ending there (a cliff that sends you back is never a state)."""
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


@dataclass(frozen=True)
class Optimum:
    """What the best policy gets: V*, Q* for ``gamma``, and the best return from the start."""

    gamma: float
    values: np.ndarray  # V*(s)
    q: np.ndarray  # Q*(s, a)
    optimal: np.ndarray  # bool, states × actions: a is an optimal action in s
    reachable: np.ndarray  # bool per state
    start: np.ndarray  # the start distribution
    horizon: int  # the step limit the best return is for
    best_return: float  # the best expected (undiscounted) return from the start within ``horizon`` steps
    converged: bool

    @property
    def start_value(self) -> float:
        """V* of the start (for γ): what an agent's own start value converges to."""
        return float(self.start @ self.values)

    @property
    def n_reachable(self) -> int:
        return int(self.reachable.sum())


def solve(model: Model, start: np.ndarray, gamma: float, horizon: int,
          stop: Callable[[], bool] | None = None) -> Optimum | None:
    """Value iteration to convergence for ``gamma``, and backward induction over ``horizon`` steps.
    None if ``stop`` (checked every sweep) said so first."""
    m = SparseModel(model)
    start = np.array(start, dtype=np.float64)
    where = reachable(m, start)
    v = np.zeros(m.n_states)
    converged = False
    for _ in range(MAX_SWEEPS):
        if stop is not None and stop():
            return None
        q = m.backup(v, gamma)
        new = q.max(axis=1)
        # States nobody can reach may grow without bound (γ = 1, walled in): they cannot affect the rest.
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
    for array in (values, q, optimal, where, start):
        array.flags.writeable = False  # shared by every session of the world, across threads
    return Optimum(gamma=gamma, values=values, q=q, optimal=optimal, reachable=where, start=start,
                   horizon=horizon, best_return=float(start @ left), converged=converged)


_cache: dict[tuple, Optimum] = {}
_lock = threading.Lock()


def for_env(env: Any, gamma: float, horizon: int, key: Any = None, stop: Callable[[], bool] | None = None) -> Optimum | None:
    """The optimum of ``env`` (its ``unwrapped.P``), or None for a world without a model (or when
    ``stop`` said so). With a ``key`` (a scene's text, say) it is kept for the same key, γ and horizon."""
    world = env.unwrapped
    model = getattr(world, "P", None)
    if model is None:
        return None
    cache_key = None if key is None else (key, float(gamma), int(horizon))
    with _lock:
        if cache_key in _cache:
            return _cache[cache_key]
    start = getattr(world, "initial_state_distrib", None)
    if start is None:
        start = np.zeros(len(model))
        start[int(world.start_state)] = 1.0
    found = solve(model, np.asarray(start), float(gamma), int(horizon), stop)
    if found is not None and cache_key is not None:
        with _lock:
            if len(_cache) >= 32:
                _cache.clear()
            _cache[cache_key] = found
    return found


@dataclass(frozen=True)
class Report:
    """How a greedy policy and its values compare with the optimum, over the reachable states."""

    optimal_states: int  # reachable states whose greedy action is optimal
    reachable_states: int
    max_error: float  # max |V − V*| over the reachable states
    start_value: float  # the agent's own V at the start
    optimal_start_value: float  # V* at the start
    wrong: np.ndarray  # bool per state: reachable, and the greedy action is not optimal


def compare(opt: Optimum, greedy: np.ndarray, values: np.ndarray | None) -> Report:
    """``greedy``: the agent's action in every state; ``values``: its V(s) (None: not compared)."""
    greedy = np.asarray(greedy, dtype=np.int64)
    good = opt.optimal[np.arange(len(greedy)), greedy]
    wrong = opt.reachable & ~good
    if values is None:
        error, start_value = float("nan"), float("nan")
    else:
        values = np.asarray(values, dtype=np.float64)
        error = float(np.max(np.abs(values - opt.values)[opt.reachable])) if opt.n_reachable else 0.0
        start_value = float(opt.start @ values)
    return Report(optimal_states=opt.n_reachable - int(wrong.sum()), reachable_states=opt.n_reachable,
                  max_error=error, start_value=start_value, optimal_start_value=opt.start_value, wrong=wrong)


def compare_agent(opt: Optimum, agent: Any) -> Report:
    """:func:`compare` for an agent: its greedy actions and values as its view shows them."""
    view = agent.view(None)
    greedy = view.greedy if view.greedy is not None else [agent.greedy(s) for s in range(len(opt.values))]
    return compare(opt, np.asarray(greedy), view.values)


class Reporter:
    """The comparison for snapshots: at most every ``period`` seconds while training (each copies the table)."""

    def __init__(self, period: float = 0.5) -> None:
        self.period, self.report, self.at = period, None, -math.inf

    def get(self, opt: Optimum, agent: Any, fresh: bool) -> Report:
        now = time.perf_counter()
        if fresh or self.report is None or now - self.at >= self.period:
            self.report, self.at = compare_agent(opt, agent), now
        return self.report


def optimal_paths(opt: Optimum, intended: Callable[[int, int], tuple[int, bool]], start: int,
                  limit: int = 10_000) -> list[tuple[tuple[int, ...], bool]]:
    """Every path π* can take from ``start``, following each tied optimal action in turn:
    ``intended(s, a)`` is the cell the move means to reach and whether the episode ends there.
    Each path is (cells, ends): ``ends`` False means it comes back to a cell it has visited, so
    it never ends. At most ``limit`` paths (a world full of ties has many)."""
    paths: list[tuple[tuple[int, ...], bool]] = []
    todo = [(int(start),)]
    while todo and len(paths) < limit:
        cells = todo.pop()
        s = cells[-1]
        for a in np.flatnonzero(opt.optimal[s]).tolist()[::-1]:
            s2, done = intended(s, a)
            if done:
                paths.append((cells + (s2,), True))
            elif s2 in cells:
                paths.append((cells + (s2,), False))
            else:
                todo.append(cells + (s2,))
    return paths
