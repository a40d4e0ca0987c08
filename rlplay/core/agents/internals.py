"""What a deep agent's training looks like from inside: numbers over time, as plain data.

An agent records a few numbers per update into a :class:`Trace` (ring buffers: appending is all
the training pays for) and hands out an immutable :class:`Internals` when a snapshot is made, so
a panel only draws it, whichever thread or process trained. The names follow what people look at
in Stable-Baselines3's logger and PufferLib's dashboard: ``approx_kl``, ``clip_fraction``,
``explained_variance``, ``entropy``, ``grad_norm``, TD errors and Q-values.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Iterable

import numpy as np

HISTORY = 120  # points per sparkline: a panel a few dozen cells wide shows the recent ones
HIST_BINS = 16


@dataclass(frozen=True)
class Series:
    """One number over the agent's recent updates (oldest first), for a sparkline."""

    name: str
    values: tuple[float, ...]

    @property
    def last(self) -> float | None:
        return self.values[-1] if self.values else None


@dataclass(frozen=True)
class Histogram:
    """Counts of values in equal bins from ``low`` to ``high``."""

    name: str
    counts: tuple[int, ...]
    low: float
    high: float
    n: int

    @classmethod
    def of(cls, name: str, values: np.ndarray, bins: int = HIST_BINS, tail: float = 0.02) -> "Histogram":
        """Bins from the ``tail`` to the 1 − ``tail`` quantile; values beyond go into the end bins (a few
        large TD errors would otherwise squeeze the rest into one bar)."""
        values = values[np.isfinite(values)]
        if values.size == 0:
            return cls(name, (), 0.0, 0.0, 0)
        ordered = np.sort(values)  # quantiles by position: a third of np.quantile's time
        n = ordered.size
        low, high = float(ordered[int(tail * (n - 1))]), float(ordered[int(round((1.0 - tail) * (n - 1)))])
        if high <= low:
            high = low + 1e-9
        where = ((np.clip(values, low, high) - low) / (high - low) * bins).astype(np.int64)
        counts = np.bincount(np.minimum(where, bins - 1), minlength=bins)
        return cls(name, tuple(int(c) for c in counts), low, high, int(values.size))


@dataclass(frozen=True)
class ActionValues:
    """Q(s, a) over a sample of stored states: mean and spread per action."""

    actions: tuple[str, ...]
    mean: tuple[float, ...]
    std: tuple[float, ...]
    states: int


@dataclass(frozen=True)
class Internals:
    """A deep agent's internals at one moment: what the panel draws, nothing it must compute."""

    algo: str
    updates: int  # gradient steps (DQN) or updates (policy methods) so far
    series: tuple[Series, ...] = ()
    histograms: tuple[Histogram, ...] = ()
    facts: tuple[tuple[str, str], ...] = ()  # ("replay", "12,000 / 100,000"): one line each
    q_values: ActionValues | None = None
    bugs: tuple[str, ...] = ()  # defects switched on (see rlplay.core.params, ``bug``)

    def get(self, name: str) -> Series | None:
        return next((s for s in self.series if s.name == name), None)


@dataclass
class Trace:
    """Recent values of named numbers, and the recent TD errors (DQN) for a histogram."""

    names: Iterable[str]
    history: int = HISTORY
    series: dict[str, deque] = field(init=False)
    td_errors: deque = field(init=False)
    updates: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        self.series = {name: deque(maxlen=self.history) for name in self.names}
        self.td_errors = deque(maxlen=8)  # the last 8 batches' TD errors, one array each

    def add(self, **values: float | None) -> None:
        """One update's numbers (a name left out or None keeps its series as it was)."""
        self.updates += 1
        for name, value in values.items():
            if value is not None:
                self.series[name].append(float(value))

    def frozen(self) -> tuple[Series, ...]:
        return tuple(Series(name, tuple(values)) for name, values in self.series.items())

    def td_histogram(self) -> Histogram | None:
        if not self.td_errors:
            return None
        return Histogram.of("TD error", np.concatenate(list(self.td_errors)))


def mean_and_var(x: np.ndarray) -> tuple[float, float]:
    """np.mean and np.var (ddof 0) of a 1-d array, by their arithmetic without their Python layers.
    Traced right after an update, whose work has pushed numpy out of the caches, every call layer
    costs several times what it does warm: the trace took 233 µs an update with np.mean and
    np.var, 91 µs with this (cartpole-ppo, medians of 4 runs of 20,000 steps)."""
    n = x.size
    mean = np.add.reduce(x) / n
    d = x - mean
    return float(mean), float(np.add.reduce(d * d) / n)


def explained_variance(predicted: np.ndarray, target: np.ndarray) -> float | None:
    """1 − Var[target − predicted] / Var[target] (SB3's ``explained_variance``): 1 is a perfect critic,
    0 no better than a constant, below 0 worse. None when the targets do not vary."""
    var = mean_and_var(target)[1]
    return None if var == 0 else 1.0 - mean_and_var(target - predicted)[1] / var
