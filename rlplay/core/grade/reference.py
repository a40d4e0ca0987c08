"""The reference arithmetic the grader compares with: the book's formulas, written out plainly.

Deliberately independent of rlplay's agents (no shared helper), so a built-in is graded too.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np


@dataclass(frozen=True)
class Rule:
    says: str  # what the target bootstraps from, for the check's name
    hint: str
    needs_next_action: bool
    bootstrap: Callable[[np.ndarray, float, int | None], float]  # Q(s′,·), ε, a′ -> the value of s′

    def target(self, q: np.ndarray, t: Any, gamma: float, epsilon: float, next_action: int | None) -> float:
        if t.terminated:
            return float(t.reward)
        return float(t.reward) + gamma * self.bootstrap(q[t.next_obs], epsilon, next_action)


TARGETS = {
    "q-learning": Rule("target uses max_a′ Q(s′,a′)", "Q-learning's target is r + γ max_a′ Q(s′,a′), whatever is done next",
                       False, lambda row, eps, a: float(max(row))),
    "sarsa": Rule("target uses Q(s′,a′) of the a′ taken next", "SARSA's target is r + γ Q(s′,a′) for the a′ it will take, not max",
                  True, lambda row, eps, a: float(row[a])),
    "expected-sarsa": Rule("target uses Σ_a′ π(a′|s′) Q(s′,a′), π ε-greedy",
                           "Expected SARSA's target averages Q(s′,·) over the ε-greedy policy: ε/|A| each, 1 − ε more on the best",
                           False, lambda row, eps, a: float(eps * np.mean(row) + (1 - eps) * max(row))),
}


def td_step(q: float, target: float, alpha: float) -> float:
    return q + alpha * (target - q)


def sweep(model: dict, v: np.ndarray, gamma: float, kind: str) -> np.ndarray:
    """One two-array sweep: value iteration's max, or the equiprobable random policy's mean."""
    new = np.zeros_like(v)
    for s in range(len(v)):
        qs = [sum(p * (r + (0.0 if done else gamma * v[s2])) for p, s2, r, done in model[s][a]) for a in range(len(model[s]))]
        new[s] = max(qs) if kind == "max" else sum(qs) / len(qs)
    return new


def first_visit_q(episodes: list[list[tuple[int, int, float]]], tails: list[float], gamma: float, shape: tuple[int, int],
                  alpha: float | None) -> np.ndarray:
    """Q after first-visit Monte Carlo on ``episodes`` of (s, a, r), each return continued by its tail."""
    q, n = np.zeros(shape), np.zeros(shape)
    for steps, tail in zip(episodes, tails):
        g, returns = tail, []
        for s, a, r in reversed(steps):
            g = gamma * g + r
            returns.append(g)
        returns.reverse()
        seen = set()
        for i, (s, a, _) in enumerate(steps):
            if (s, a) in seen:
                continue
            seen.add((s, a))
            n[s, a] += 1
            q[s, a] += (alpha if alpha is not None else 1.0 / n[s, a]) * (returns[i] - q[s, a])
    return q
