"""SARSA(λ) (Rummery & Niranjan 1994; Sutton & Barto §12.7): SARSA with eligibility traces.

    δ = r + γ Q(s', a') − Q(s, a),          a' ~ ε-greedy(s')
    e(s, a) ← e(s, a) + 1   (accumulating)   or   e(s, a) ← 1   (replacing)
    for every pair:  Q ← Q + α δ e,   e ← γ λ e

One TD error updates every recently visited pair at once, each in proportion to its trace, so
news of a reward runs back along the whole path in one step instead of one pair per visit.
λ = 0 is one-step SARSA; λ = 1 approaches Monte Carlo. Traces reset when an episode ends.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from rlplay.core.agents.base import Transition, Update
from rlplay.core.agents.sarsa import Sarsa
from rlplay.core.agents.tabular import TabularConfig
from rlplay.core.params import hp

TRACE_FLOOR = 1e-4  # a trace below this moves Q by under 0.01% of the step's change: dropped


@dataclass(frozen=True)
class TraceConfig(TabularConfig):
    """Settings of the trace methods: the TD settings plus λ and the kind of trace."""

    lam: float = hp(0.9, "Trace decay λ: how far back each TD error reaches (0 = one-step).", low=0.0, high=1.0)
    traces: str = hp("replacing", "accumulating: each visit adds 1 to e(s, a); replacing: sets it to 1.",
                     choices=("accumulating", "replacing"))


class SarsaLambda(Sarsa):
    algo = "sarsa-lambda"
    Config = TraceConfig
    summary = "SARSA with eligibility traces: one TD error updates the recent path"
    update_rule: ClassVar[str] = "δ = r + γ Q(s',a') − Q(s,a);  e(s,a) ← e(s,a)+1 (or 1);  ∀(s,a): Q ← Q + α δ e,  e ← γ λ e"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.traces: dict[tuple[int, int], float] = {}  # only the non-zero ones: e(s, a)

    def bootstrap(self, t: Transition, next_action: int) -> tuple[float, bool]:
        """The value of s' in the target, and whether the traces live on (SARSA: Q(s', a'), always)."""
        return self.q[t.next_obs][next_action], True

    def learn(self, t: Transition) -> Update:
        cfg = self.config
        next_action = None
        keep = True
        if t.terminated:
            target = t.reward
        else:
            next_action = self.epsilon_greedy(t.next_obs)
            if not t.truncated:  # a truncated episode restarts elsewhere: a' is never taken
                self._next = (t.next_obs, next_action)
            value, keep = self.bootstrap(t, next_action)
            target = t.reward + cfg.gamma * value
        before = self.q[t.obs][t.action]
        delta = target - before
        key = (t.obs, t.action)
        self.traces[key] = 1.0 if cfg.traces == "replacing" else self.traces.get(key, 0.0) + 1.0
        step, decay = cfg.alpha * delta, (cfg.gamma * cfg.lam if keep else 0.0)
        changed, largest = len(self.traces), abs(step) * max(self.traces.values())
        for (s, a), e in list(self.traces.items()):
            self.q[s][a] += step * e
            if e * decay < TRACE_FLOOR:
                del self.traces[(s, a)]
            else:
                self.traces[(s, a)] = e * decay
        note = f"traces: {changed} pair{'s' * (changed != 1)} updated, largest change {largest:.3g}"
        if not keep:
            note += "; a′ exploratory: traces cut"
        return Update("td", target, delta, before, self.q[t.obs][t.action], next_action=next_action, note=note)

    def end_episode(self):
        self.traces.clear()
        return super().end_episode()
