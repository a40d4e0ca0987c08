"""The plotted line of the prediction agents: their RMS error against the exact values.

A prediction agent's returns say nothing about what it learns (the random walk's are ±1 by chance),
so where the agent's view has ``rms_error`` (the model's exact values are known) the plot shows that
error instead, one point per frame that saw new episodes, downsampled like the returns.
"""

from __future__ import annotations

from typing import Any

from rlplay.core.run.metrics import ReturnHistory

RANDOM_WALK_1000 = "rlplay/RandomWalk1000-v0"  # no model in its world: the env's module has the true values


class ErrorLine:
    def __init__(self, env_id: str = "") -> None:
        self.env_id = env_id
        self.history = ReturnHistory()
        self._episodes = -1
        self.title = "√VE against the true values" if env_id == RANDOM_WALK_1000 else "RMS error against the exact values"

    def error(self, snap: Any) -> float | None:
        rms = snap.view.stats.get("rms_error")
        if rms is None and self.env_id == RANDOM_WALK_1000 and snap.view.values is not None:
            from rlplay.core.envs.random_walk_1000 import rms_error

            rms = rms_error(snap.view.values)  # the book's measure (Figures 9.1, 9.2): μ-weighted
        return rms

    def points(self, snap: Any) -> tuple[tuple[int, ...], tuple[float, ...]] | None:
        """(episode, RMS error) so far, or None where the agent has no error to plot."""
        rms = self.error(snap)
        if rms is None:
            return None
        if snap.episodes != self._episodes:
            if snap.episodes < self._episodes:  # a reset: a new line
                self.history = ReturnHistory()
            self._episodes = snap.episodes
            self.history.add(snap.episodes, float(rms))
        return self.history.points()
