"""On-policy first-visit Monte Carlo control (Sutton & Barto §5.3–5.4), with exploring starts.

    at the episode's end, for t = T−1 … 0:   G ← γ G + r_{t+1}
    if (s_t, a_t) is the pair's first visit:  N(s_t, a_t) += 1,   Q(s_t, a_t) ← Q + (G − Q) / N

No bootstrapping: every update waits for the episode's real return, so nothing is learned
until an episode ends. Acting is ε-greedy (an ε-soft policy). With exploring starts the
first action of every episode is uniformly random, so every pair the start states allow keeps
being tried; with ε = 0 that is the book's Monte Carlo ES (Blackjack, Figure 5.2). The start
state is the env's own: on Blackjack every deal is possible; a grid starts on its S.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Mapping

import numpy as np

from rlplay.core.agents.base import Transition, Update
from rlplay.core.agents.tabular import TabularAgent, TabularConfig
from rlplay.core.params import hp


@dataclass(frozen=True)
class MonteCarloConfig(TabularConfig):
    """Settings of Monte Carlo control."""

    alpha: float | None = hp(None, "Step size α; none: 1/N(s, a), the average of all returns seen (the book's).",
                             type=float, optional=True, low=0.0, low_open=True, high=1.0)
    gamma: float = hp(1.0, "Discount factor γ for future rewards.", low=0.0, high=1.0)
    exploring_starts: bool = hp(False, "Exploring starts: the first action of every episode is uniformly random.")


class MonteCarlo(TabularAgent):
    algo = "monte-carlo"
    on_policy = True
    Config = MonteCarloConfig
    summary = "first-visit Monte Carlo control: averages of real returns, updated at episode end"
    update_rule: ClassVar[str] = "at episode end, each first visit of (s,a): G ← return from it;  Q(s,a) ← Q(s,a) + (G − Q(s,a)) / N(s,a)"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.visits = [[0] * self.n_actions for _ in self.q]  # N(s, a): returns averaged so far
        self.episode: list[tuple[int, int, float]] = []  # (s, a, r) of the episode so far

    def act(self, obs: Any) -> int:
        if self.config.exploring_starts and not self.episode:
            return min(int(self._uniform() * self.n_actions), self.n_actions - 1)
        return self.epsilon_greedy(obs)

    def learn(self, t: Transition) -> Update:
        self.episode.append((t.obs, t.action, t.reward))
        if not (t.terminated or t.truncated):
            return Update("stored", note=f"Monte Carlo: no update until the episode ends ({len(self.episode)} steps so far)")
        # Cut by a time limit: the return goes on past the cut; its tail is estimated by max Q(s', ·).
        tail = 0.0 if t.terminated else max(self.q[t.next_obs])
        return self.update_episode(tail, truncated=t.truncated)

    def update_episode(self, tail: float, truncated: bool = False) -> Update:
        """Every first visit's Q moved toward its return; the last step's pair reported in full."""
        cfg, steps = self.config, self.episode
        first = {}
        for i, (s, a, _) in enumerate(steps):
            first.setdefault((s, a), i)
        g = tail
        returns = [0.0] * len(steps)
        for i in range(len(steps) - 1, -1, -1):
            g = cfg.gamma * g + steps[i][2]
            returns[i] = g
        used = []
        last_s, last_a, _ = steps[-1]
        before = self.q[last_s][last_a]
        for (s, a), i in first.items():
            self.visits[s][a] += 1
            step = cfg.alpha if cfg.alpha is not None else 1.0 / self.visits[s][a]
            self.q[s][a] += step * (returns[i] - self.q[s][a])
            used.append(returns[i])
        self.episode = []
        shown = ", ".join(f"{g:.3g}" for g in used[:6]) + (", …" if len(used) > 6 else "")
        note = f"episode end: {len(used)} first visit{'s' * (len(used) != 1)} updated; returns G: {shown}"
        if truncated:
            note += " (tail estimated: time limit)"
        g_last = returns[first[(last_s, last_a)]]
        return Update("episode", g_last, g_last - before, before, self.q[last_s][last_a], note=note)

    def end_episode(self):
        self.episode = []
        return super().end_episode()

    def state_dict(self) -> dict[str, Any]:
        return {**super().state_dict(), "visits": np.array(self.visits, dtype=np.int64)}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        super().load_state_dict(state)
        visits = np.asarray(state.get("visits", np.zeros((len(self.q), self.n_actions))), dtype=np.int64)
        if visits.shape != (len(self.q), self.n_actions):
            raise ValueError(f"the visit counts are {visits.shape[0]}×{visits.shape[1]}; this world needs {len(self.q)}×{self.n_actions}")
        self.visits = visits.tolist()
