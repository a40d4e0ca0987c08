"""The exact optimum of a world with a transition model, and how far an agent's policy is from it.

For every world that exposes ``P[s][a] = [(p, s', r, terminated), ...]`` (the grid scenes,
gymnasium's toy-text worlds) :func:`solve` computes, once per world and γ:

* V* and Q* for the agent's γ, by value iteration to convergence over the states the agent can
  be in (:func:`reachable`): the yardstick for its values and its greedy policy;
* the best expected return from the start within the episode's step limit (the evaluation cap
  where there is none), undiscounted the way the reward plot shows returns, by backward
  induction over the steps left (the tests' oracle ``tests/support/exact.py`` does the same
  with dense arrays).

The model is kept as arrays of outcomes (a few per state and action), so a sweep is a handful of
array operations, and the step-limited return stops once it no longer changes: a 120 × 120 maze
costs a fraction of a second.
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
    """The model as arrays of outcomes, ``width`` per (s, a) (a shorter list padded with p = 0):
    ``next[k, a, s]`` and ``weight[k, a, s]`` = p (1 − terminated) of the k-th outcome of a in s.
    Actions first, so that the max over them is taken over whole rows."""

    def __init__(self, model: Model) -> None:
        self.n_states, self.n_actions = len(model), len(model[0])
        lists = [model[s][a] for a in range(self.n_actions) for s in range(self.n_states)]
        self.width = max(len(outcomes) for outcomes in lists)
        pad = [(0.0, 0, 0.0, True)] * self.width
        flat = [o for outcomes in lists for o in (outcomes if len(outcomes) == self.width else
                                                   list(outcomes) + pad[len(outcomes):])]
        shape = (self.n_actions * self.n_states, self.width)  # as listed; then outcome, action, state

        def column(i: int, dtype: type) -> np.ndarray:
            # From a generator, not np.array(a tuple): one long C call would hold the GIL (the UI
            # waits while the optimum is found beside training); a generator lets it go now and then.
            values = np.fromiter((o[i] for o in flat), dtype=dtype, count=len(flat))
            return np.ascontiguousarray(values.reshape(shape).T.reshape(self.width, self.n_actions, self.n_states))

        p, reward = column(0, np.float64), column(2, np.float64)
        self.next = column(1, np.int64)
        self.weight = np.ascontiguousarray(p * np.where(column(3, bool), 0.0, 1.0))
        # Outcome by outcome from 0.0, as np.bincount adds them: the sums are the same to the bit.
        self.expected_reward = np.zeros((self.n_actions, self.n_states))
        for row in p * reward:
            self.expected_reward += row

    def backup_by_action(self, v: np.ndarray, gamma: float) -> np.ndarray:
        """Q(s, a) = Σ p [r + γ V(s') (1 − terminated)] as ``[a, s]``, for every state and action at once."""
        going = self.weight[0] * v[self.next[0]]  # the first outcome without the 0.0 before it: r + γ·(±0) is r
        for weight, after in zip(self.weight[1:], self.next[1:]):
            going += weight * v[after]
        going *= gamma
        going += self.expected_reward
        return going

    def backup(self, v: np.ndarray, gamma: float) -> np.ndarray:
        """Q(s, a) as ``[s, a]``."""
        return np.ascontiguousarray(self.backup_by_action(v, gamma).T)

    def successors(self, states: np.ndarray) -> np.ndarray:
        """Every s' some action leads to from one of ``states`` without the episode ending there."""
        return self.next[:, :, states][self.weight[:, :, states] > 0]


def reachable(m: SparseModel, start: np.ndarray) -> np.ndarray:
    """The states the agent can be in while acting: the start states and every s' some action can
    lead to without the episode ending there (a cliff that sends you back is never a state)."""
    seen = start > 0
    frontier = np.flatnonzero(seen)
    while len(frontier):  # breadth first: each state's outcomes are looked at once
        new = np.unique(m.successors(frontier))
        frontier = new[~seen[new]]
        seen[frontier] = True
    return seen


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


def best_within(m: SparseModel, start: np.ndarray, where: np.ndarray, horizon: int,
                stop: Callable[[], bool] | None = None) -> float | None:
    """The best expected undiscounted return from ``start`` within ``horizon`` steps, by backward
    induction; it stops early once the reachable states' values stop changing to the bit (the
    reachable states only ever look at reachable states, and ``start`` is 0 everywhere else)."""
    left = np.zeros(m.n_states)
    for _ in range(horizon):
        if stop is not None and stop():
            return None
        new = m.backup_by_action(left, 1.0).max(axis=0)
        settled = not np.any((new != left) & where)
        left = new
        if settled:
            break
    return float(start @ left)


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
        new = m.backup_by_action(v, gamma).max(axis=0)
        # States nobody can reach may grow without bound (γ = 1, walled in): they cannot affect the rest.
        converged = not where.any() or float(np.max(np.abs(new - v), where=where, initial=0.0)) <= THETA
        v = new
        if converged:
            break
    q = m.backup(v, gamma)
    optimal = q >= q.max(axis=1, keepdims=True) - TIE * np.maximum(1.0, np.abs(q.max(axis=1, keepdims=True)))
    best = best_within(m, start, where, horizon, stop)
    if best is None:
        return None
    values = q.max(axis=1)
    for array in (values, q, optimal, where, start):
        array.flags.writeable = False  # shared by every session of the world, across threads
    return Optimum(gamma=gamma, values=values, q=q, optimal=optimal, reachable=where, start=start,
                   horizon=horizon, best_return=best, converged=converged)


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
