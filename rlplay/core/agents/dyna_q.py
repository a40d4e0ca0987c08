"""Dyna-Q (Sutton 1990; Sutton & Barto §8.2): Q-learning plus planning with a learned model.

    real step:   Q(s, a) ← Q(s, a) + α [r + γ max_a' Q(s', a') − Q(s, a)];   Model(s, a) ← (r, s')
    then n times: (s, a) ← a pair seen before, (r, s') ← Model(s, a), the same Q-learning update

The model remembers the last outcome of every pair tried (the book's deterministic model), and
each real step is followed by ``planning_steps`` simulated ones: the agent rehearses what it
knows. With prioritized sweeping (§8.4) the simulated updates go first to the pairs whose value
would change most: the real step's, then the predecessors of every state whose value moved.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass
from typing import Any, ClassVar, Mapping, Sequence

import numpy as np

from rlplay.core.agents.base import AgentView, Transition, Update
from rlplay.core.agents.tabular import TabularAgent, TabularConfig
from rlplay.core.params import hp


@dataclass(frozen=True)
class DynaConfig(TabularConfig):
    """Settings of Dyna-Q: the Q-learning settings plus the planning ones."""

    planning_steps: int = hp(5, "Simulated updates from the model after every real step (0 = Q-learning).", low=0, high=10_000)
    prioritized: bool = hp(False, "Prioritized sweeping: plan the pairs with the largest expected change first.")
    theta: float = hp(1e-4, "Prioritized sweeping: a pair joins the queue only if its change would exceed θ.", low=0.0)


class DynaQ(TabularAgent):
    algo = "dyna-q"
    Config = DynaConfig
    summary = "Q-learning plus simulated updates from a learned model"
    update_rule: ClassVar[str] = "Q(s,a) ← Q(s,a) + α[r + γ max_a' Q(s',a') − Q(s,a)], then n more from Model(s,a) → (r, s')"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.model: dict[tuple[int, int], tuple[float, int, bool]] = {}  # (s, a) → (r, s', terminated)
        self.seen: list[tuple[int, int]] = []  # the model's pairs in the order first tried: sampled uniformly
        self.predecessors: dict[int, set[tuple[int, int]]] = {}  # s' → pairs the model says lead there
        self.queue: list[tuple[float, int, int, int]] = []  # (−priority, tiebreak, s, a): prioritized sweeping
        self._pushed = 0

    def target(self, r: float, s2: int, terminated: bool) -> float:
        return r if terminated else r + self.config.gamma * max(self.q[s2])

    def learn(self, t: Transition) -> Update:
        self.remember(t.obs, t.action, t.reward, t.next_obs, t.terminated)
        update = self.td_update(t, self.target(t.reward, t.next_obs, t.terminated))
        n = self.config.planning_steps
        if self.config.prioritized:
            self._push(t.obs, t.action, abs(update.td_error))
            done = self._sweep(n)
            how = f"{done} prioritized planning update{'s' * (done != 1)} ({len(self.queue)} queued)"
        else:
            done = self._plan(n)
            how = f"{done} planning update{'s' * (done != 1)}"
        return update._replace(note=f"then {how}; the model knows {len(self.model)} pairs")

    def remember(self, s: int, a: int, r: float, s2: int, terminated: bool) -> None:
        """Model(s, a) ← (r, s', terminated): the last outcome seen."""
        old = self.model.get((s, a))
        if old is None:
            self.seen.append((s, a))
        elif old[1] != s2:
            self.predecessors[old[1]].discard((s, a))
        self.model[(s, a)] = (r, s2, terminated)
        self.predecessors.setdefault(s2, set()).add((s, a))

    def _simulate(self, s: int, a: int) -> float:
        """One update from the model's outcome of (s, a); the TD error it had."""
        r, s2, terminated = self.model[(s, a)]
        row = self.q[s]
        error = self.target(r, s2, terminated) - row[a]
        row[a] += self.config.alpha * error
        return error

    def _plan(self, n: int) -> int:
        seen = self.seen
        for _ in range(n):
            s, a = seen[min(int(self._uniform() * len(seen)), len(seen) - 1)]
            self._simulate(s, a)
        return n

    def _push(self, s: int, a: int, priority: float) -> None:
        if priority > self.config.theta:
            self._pushed += 1
            heapq.heappush(self.queue, (-priority, self._pushed, s, a))

    def _sweep(self, n: int) -> int:
        """Up to n updates, most urgent first; each pushes the predecessors of the state it changed."""
        done = 0
        while self.queue and done < n:
            _, _, s, a = heapq.heappop(self.queue)
            self._simulate(s, a)
            done += 1
            v = max(self.q[s])
            for ps, pa in self.predecessors.get(s, ()):
                r, _, terminated = self.model[(ps, pa)]
                self._push(ps, pa, abs(r + (0.0 if terminated else self.config.gamma * v) - self.q[ps][pa]))
        return done

    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:
        view = super().view(obs, states)
        known = frozenset(s for s, _ in self.model)
        return AgentView(view.current, view.q_table, view.values, view.greedy,
                         stats={"model_states": known, "model_pairs": len(self.model)})

    def state_dict(self) -> dict[str, Any]:
        pairs = [(s, a, *self.model[(s, a)]) for s, a in self.seen]
        return {**super().state_dict(), "model": np.array(pairs, dtype=np.float64).reshape(-1, 5)}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        super().load_state_dict(state)
        self.model, self.seen, self.predecessors, self.queue = {}, [], {}, []
        for s, a, r, s2, terminated in np.asarray(state.get("model", np.zeros((0, 5))), dtype=np.float64).tolist():
            self.remember(int(s), int(a), r, int(s2), bool(terminated))
