"""What the bandit agents share (Sutton & Barto, chapter 2): one state, an estimate per arm, pull counts.

A bandit world has one state, so Q is a row of k numbers and ``learn`` sees only (arm, reward).
The incremental update of section 2.4 is the one rule of the value methods::

    N(a) ← N(a) + 1;   Q(a) ← Q(a) + α_N [R − Q(a)],   α_N = 1/N(a) (sample average) or a constant α

Ties between equal estimates are broken at random while acting (seeded: runs stay byte-identical).
The view's ``stats`` carry the pull counts, which the playground draws beside each arm's Q.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from rlplay.core.agents.base import Agent, AgentView, Transition, Update, World
from rlplay.core.params import hp


def step_size(doc_default: str) -> Any:
    return hp(None, f"Step size α; none: {doc_default}", type=float, optional=True, low=0.0, low_open=True, high=1.0)


class BanditAgent(Agent):
    """Q(a), N(a) and a cheap stream of uniform draws; subclasses choose the arm."""

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        if world.n_states != 1:
            raise ValueError(f"{self.algo} is for bandits: one state, one pull per step (this world has {world.n_states} states)")
        self.k = world.n_actions
        self.q = [float(getattr(config, "q_init", 0.0))] * self.k
        self.n = [0] * self.k
        self.t = 0
        self._random = np.random.Generator(np.random.PCG64(self.rng.integers(2**63))).random
        self._draws: list[float] = []

    def _uniform(self) -> float:
        if not self._draws:  # blocks of 1024: one numpy call instead of one per pull
            self._draws = self._random(1024).tolist()
        return self._draws.pop()

    def _argmax(self, row: list[float]) -> int:
        top = max(row)
        if row.count(top) == 1:
            return row.index(top)
        tied = [a for a, v in enumerate(row) if v == top]
        return tied[min(int(self._uniform() * len(tied)), len(tied) - 1)]

    def greedy(self, obs: Any) -> int:
        return self.q.index(max(self.q))

    def count(self, t: Transition) -> None:
        self.n[t.action] += 1
        self.t += 1

    def average(self, t: Transition, alpha: float | None) -> Update:
        """Q(a) ← Q(a) + α [R − Q(a)], α = 1/N(a) when ``alpha`` is None."""
        self.count(t)
        a, before = t.action, self.q[t.action]
        error = t.reward - before
        self.q[a] = before + (alpha if alpha is not None else 1.0 / self.n[a]) * error
        return Update("td", t.reward, error, before, self.q[a])

    def preferences(self) -> list[float]:
        """What the bars show as the agent's estimate of each arm (Q; the gradient bandit: H)."""
        return self.q

    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:
        row = np.array([self.preferences()], dtype=np.float64)
        return AgentView(current={"q": tuple(row[0])}, q_table=row, values=row.max(axis=1),
                         greedy=np.array([self.greedy(0)]), stats={"pulls": tuple(self.n), "t": self.t})

    def state_dict(self) -> dict[str, Any]:
        return {"q_table": np.array([self.q], dtype=np.float64), "pulls": np.array(self.n, dtype=np.int64)}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        q = np.asarray(state["q_table"], dtype=np.float64)
        if q.shape != (1, self.k):
            raise ValueError(f"the saved estimates are {q.shape}; this bandit needs 1×{self.k}")
        self.q = q[0].tolist()
        self.n = [int(v) for v in state.get("pulls", np.zeros(self.k))]
        self.t = sum(self.n)
