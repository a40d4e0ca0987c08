"""Per-episode records and running statistics in bounded memory.

A million-episode run keeps: the last 100 returns exactly, and a return history that halves its
resolution whenever it fills (pairs of buckets merge), so memory and plot cost stay fixed.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class EpisodeRecord:
    episode: int  # 1-based
    ret: float
    length: int
    epsilon: float | None
    steps: int  # cumulative env steps at the end of this episode
    terminated: bool  # False: truncated (time limit) or stopped by hand
    loss: float | None = None
    actor: str = "agent"  # "human": a person took at least one of its actions
    optimal: bool | None = None  # bandits: the arm pulled was a best one (the env's info["optimal"])

    def to_json(self) -> dict:
        # Fixed key order, so the same run writes the same bytes; built by hand, not by asdict(),
        # which deep-copies and cost more than a bandit's whole step.
        out = {"episode": self.episode, "return": self.ret, "length": self.length, "epsilon": self.epsilon,
               "steps": self.steps, "terminated": self.terminated}
        if self.loss is not None:
            out["loss"] = self.loss
        if self.actor != "agent":  # an agent's own episodes keep their bytes
            out["actor"] = self.actor
        if self.optimal is not None:
            out["optimal"] = self.optimal
        return out


class ReturnHistory:
    """Episode returns downsampled to at most ``capacity`` buckets (mean, min and max per bucket)."""

    def __init__(self, capacity: int = 2048) -> None:
        self.capacity = capacity - capacity % 2
        self.bucket = 1  # episodes per finished bucket
        self.ends: list[int] = []  # episode number closing each bucket
        self.means: list[float] = []
        self.lows: list[float] = []
        self.highs: list[float] = []
        self._n = 0
        self._sum = 0.0
        self._low = math.inf
        self._high = -math.inf

    def add(self, episode: int, ret: float) -> None:
        self._n += 1
        self._sum += ret
        self._low = min(self._low, ret)
        self._high = max(self._high, ret)
        if self._n < self.bucket:
            return
        self.ends.append(episode)
        self.means.append(self._sum / self._n)
        self.lows.append(self._low)
        self.highs.append(self._high)
        self._n, self._sum, self._low, self._high = 0, 0.0, math.inf, -math.inf
        if len(self.ends) >= self.capacity:
            self._halve()

    def _halve(self) -> None:
        self.ends = self.ends[1::2]
        self.means = [(a + b) / 2 for a, b in zip(self.means[::2], self.means[1::2])]
        self.lows = [min(a, b) for a, b in zip(self.lows[::2], self.lows[1::2])]
        self.highs = [max(a, b) for a, b in zip(self.highs[::2], self.highs[1::2])]
        self.bucket *= 2

    def points(self) -> tuple[tuple[int, ...], tuple[float, ...]]:
        """(episode, mean return) per bucket, including the partly filled last one."""
        ends, means = list(self.ends), list(self.means)
        if self._n:
            ends.append(ends[-1] + self._n if ends else self._n)
            means.append(self._sum / self._n)
        return tuple(ends), tuple(means)


class RunStats:
    """Counters and summaries of a run so far."""

    def __init__(self) -> None:
        self.episodes = 0
        self.recent: deque[float] = deque(maxlen=100)
        self.history = ReturnHistory()
        self.best = -math.inf
        self.last: EpisodeRecord | None = None
        self.markers: deque[tuple[int, str]] = deque(maxlen=200)  # (episode, "ε=0.05") hyperparameter changes
        self.human: deque[tuple[int, float]] = deque(maxlen=200)  # (episode, return) of the episodes a person played

    def add(self, record: EpisodeRecord) -> None:
        self.episodes = record.episode
        self.recent.append(record.ret)
        self.history.add(record.episode, record.ret)
        self.best = max(self.best, record.ret)
        self.last = record
        if record.actor == "human":
            self.human.append((record.episode, record.ret))

    @property
    def mean_recent(self) -> float | None:
        return sum(self.recent) / len(self.recent) if self.recent else None
