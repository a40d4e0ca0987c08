"""A sweep's summary per configuration: over seeds, as Agarwal et al. (2021) ask for RL results.

The score of a run is its final greedy evaluation (``eval_mean_return``); its online return is the
mean return of its last 100 training episodes (exploring, as Sutton & Barto's Figure 6.4 compares
SARSA and Q-learning). Per configuration, for the score and the online return alike:
the mean, the interquartile mean (the mean of the middle half: ``scipy.stats.trim_mean(x, 0.25)``)
with a 95% percentile-bootstrap confidence interval from ``scipy.stats.bootstrap`` with a fixed
seed (so the same runs print the same interval), the share of runs whose score reaches the
scene's ``solved`` level, the median ``solved_at_steps`` and wall time, and a learning curve:
each run's episode returns averaged into bins of env steps, then the mean over seeds with its
25-75% band. scipy is the optional ``stats`` extra; without it there is no interval, and the
IQM is computed here the way ``trim_mean`` does it.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from rlplay.core.run.training import RunSpec
from rlplay.core.sweep.grid import config_labels, run_id

BOOTSTRAP_SEED = 0
CURVE_POINTS = 50
STATS_HINT = "pip install 'rlplay[stats]'"


def has_scipy() -> bool:
    try:
        import scipy.stats  # noqa: F401
    except ImportError:
        return False
    return True


def iqm(values: list[float]) -> float | None:
    if not values:
        return None
    try:
        from scipy.stats import trim_mean
    except ImportError:  # the same cut as trim_mean: int(n / 4) from each end of the sorted values
        x = np.sort(np.asarray(values, dtype=float))
        cut = int(0.25 * len(x))
        return float(x[cut:len(x) - cut].mean())
    return float(trim_mean(np.asarray(values, dtype=float), 0.25))


def iqm_ci(values: list[float], confidence: float = 0.95) -> tuple[float, float] | None:
    """The IQM's percentile-bootstrap interval; None with fewer than 2 values or without scipy."""
    if len(values) < 2 or not has_scipy():
        return None
    from scipy.stats import bootstrap, trim_mean

    result = bootstrap((np.asarray(values, dtype=float),), lambda a, axis: trim_mean(a, 0.25, axis=axis),
                       confidence_level=confidence, method="percentile",
                       rng=np.random.default_rng(BOOTSTRAP_SEED))
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


@dataclass(frozen=True)
class Curve:
    """A configuration's learning curve: env steps, and the mean and 25%/75% over its seeds."""

    steps: tuple[float, ...]
    mean: tuple[float, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    runs: int


# An episode line as EpisodeRecord.to_json writes it: its number, return and steps read without
# parsing the whole line (a sweep of 2,000 bandit runs reads two million of them).
EPISODE_LINE = re.compile(rb'^\{"episode": (\d+), "return": ([^,]+), "length": \d+, "epsilon": [^,]+, "steps": (\d+)', re.M)


def episode_returns(metrics_text: str, x: str = "steps") -> tuple[np.ndarray, np.ndarray]:
    """(env steps at each episode's end, or its number with ``x="episodes"``; its return) from a
    --metrics file; evaluation lines skipped."""
    data = metrics_text.encode("utf-8")
    found = EPISODE_LINE.findall(data)
    if len(found) == data.count(b'{"episode": '):  # every episode line has the usual layout
        if not found:
            return np.zeros(0), np.zeros(0)
        episodes, returns, steps = zip(*found)
        return (np.array(steps if x == "steps" else episodes, dtype=float),
                np.array([float(r) for r in returns], dtype=float))
    xs, returns = [], []
    for line in metrics_text.splitlines():
        if line.strip():
            row = json.loads(line)
            if "eval" not in row and "event" not in row:  # episode lines only
                xs.append(row["steps" if x == "steps" else "episode"])
                returns.append(row["return"])
    return np.asarray(xs, dtype=float), np.asarray(returns, dtype=float)


def binned_returns(metrics_texts: list[str], points: int = CURVE_POINTS, x: str = "steps",
                   smooth: int = 1) -> tuple[np.ndarray, np.ndarray] | None:
    """(bin ends, runs × bins): each run's returns (a moving mean over ``smooth`` episodes)
    averaged per bin of env steps or episodes, up to where the shortest run ends."""
    series = [s for s in (episode_returns(t, x) for t in metrics_texts) if len(s[0])]
    if not series:
        return None
    if smooth > 1:
        series = [(xs, _moving_mean(returns, smooth)) for xs, returns in series]
    end = min(xs[-1] for xs, _ in series)
    edges = np.linspace(0.0, end, points + 1)
    binned = []
    for xs, returns in series:
        keep = xs <= end
        index = np.clip(np.searchsorted(edges, xs[keep], side="left") - 1, 0, points - 1)
        counts = np.bincount(index, minlength=points)
        sums = np.bincount(index, weights=returns[keep], minlength=points)
        means = np.full(points, np.nan)
        np.divide(sums, counts, out=means, where=counts > 0)
        binned.append(_fill_gaps(means))
    return edges[1:], np.vstack(binned)


def learning_curve(metrics_texts: list[str], points: int = CURVE_POINTS) -> Curve | None:
    """Each run's returns averaged per bin of env steps (up to where the shortest run ends), over runs."""
    binned = binned_returns(metrics_texts, points)
    if binned is None:
        return None
    ends, grid = binned
    low, high = np.percentile(grid, [25, 75], axis=0)
    return Curve(tuple(ends.tolist()), tuple(grid.mean(axis=0).tolist()), tuple(low.tolist()),
                 tuple(high.tolist()), len(grid))


def iqm_band(grid: np.ndarray, confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Per column of runs × points: the IQM over runs and its bootstrap interval (as :func:`iqm_ci`,
    every column at once); no interval with fewer than 2 runs or without scipy."""
    if not has_scipy():
        return np.array([iqm(list(column)) for column in grid.T]), None, None
    from scipy.stats import bootstrap, trim_mean

    centre = trim_mean(grid, 0.25, axis=0)
    if len(grid) < 2:
        return centre, None, None
    result = bootstrap((grid,), lambda a, axis: trim_mean(a, 0.25, axis=axis), confidence_level=confidence,
                       method="percentile", rng=np.random.default_rng(BOOTSTRAP_SEED), axis=0, n_resamples=2000)
    return centre, result.confidence_interval.low, result.confidence_interval.high


def _moving_mean(values: np.ndarray, n: int) -> np.ndarray:
    """The mean of each value and the n - 1 before it (fewer at the start)."""
    sums = np.cumsum(np.insert(values, 0, 0.0))
    index = np.arange(1, len(values) + 1)
    return (sums[index] - sums[np.maximum(index - n, 0)]) / np.minimum(index, n)


def _fill_gaps(values: np.ndarray) -> np.ndarray:
    """A bin no episode ended in takes the last value before it (the first bins: the first value)."""
    filled = values.copy()
    seen = np.flatnonzero(~np.isnan(filled))
    filled[: seen[0]] = filled[seen[0]]
    for i in range(seen[0] + 1, len(filled)):
        if np.isnan(filled[i]):
            filled[i] = filled[i - 1]
    return filled


@dataclass
class ConfigSummary:
    labels: dict[str, Any]  # algo and each setting's value
    runs: int = 0  # finished without an error
    failed: int = 0
    missing: int = 0  # in the grid, not recorded yet (cancelled, not started)
    scores: list[float] = field(default_factory=list)
    mean: float | None = None
    iqm: float | None = None
    ci: tuple[float, float] | None = None
    solved: int | None = None  # runs whose score reached the scene's level; None: the scene has none
    median_solved_at_steps: float | None = None
    median_wall_seconds: float | None = None
    curve: Curve | None = None
    online: list[float] = field(default_factory=list)  # each run's mean return of its last 100 episodes
    online_iqm: float | None = None
    online_ci: tuple[float, float] | None = None

    @property
    def solve_rate(self) -> float | None:
        total = self.runs + self.failed
        return self.solved / total if self.solved is not None and total else None

    def to_json(self) -> dict[str, Any]:
        return {"labels": self.labels, "runs": self.runs, "failed": self.failed, "missing": self.missing,
                "mean": self.mean, "iqm": self.iqm, "ci_low": self.ci[0] if self.ci else None,
                "ci_high": self.ci[1] if self.ci else None, "solve_rate": self.solve_rate,
                "median_solved_at_steps": self.median_solved_at_steps,
                "median_wall_seconds": self.median_wall_seconds, "online_iqm": self.online_iqm,
                "online_ci_low": self.online_ci[0] if self.online_ci else None,
                "online_ci_high": self.online_ci[1] if self.online_ci else None}


def summarise(runs: list[RunSpec], records: Mapping[str, dict], solved: float | None,
              metrics_text: Callable[[dict], str | None] | None = None) -> list[ConfigSummary]:
    """One summary per configuration of the grid ``runs``, in grid order, from their records."""
    groups: dict[str, ConfigSummary] = {}
    texts: dict[str, list[str]] = {}
    walls: dict[str, list[float]] = {}
    solved_at: dict[str, list[int]] = {}
    for spec in runs:
        labels = config_labels(spec.labels)
        key = json.dumps(labels)
        summary = groups.setdefault(key, ConfigSummary(labels, solved=None if solved is None else 0))
        record = records.get(run_id(spec.labels))
        if record is None:
            summary.missing += 1
            continue
        if "error" in record:
            summary.failed += 1
            continue
        summary.runs += 1
        walls.setdefault(key, []).append(record["wall_seconds"])
        if record.get("solved_at_steps") is not None:
            solved_at.setdefault(key, []).append(record["solved_at_steps"])
        if record.get("mean_return_last_100") is not None:
            summary.online.append(record["mean_return_last_100"])
        score = record.get("eval_mean_return")
        if score is not None:
            summary.scores.append(score)
            if solved is not None and score >= solved:
                summary.solved += 1
        text = metrics_text(record) if metrics_text else None
        if text:
            texts.setdefault(key, []).append(text)
    for key, summary in groups.items():
        if summary.scores:
            summary.mean = float(np.mean(summary.scores))
            summary.iqm = iqm(summary.scores)
            summary.ci = iqm_ci(summary.scores)
        if summary.online:  # while learning, exploring: S&B Figure 6.4's comparison
            summary.online_iqm = iqm(summary.online)
            summary.online_ci = iqm_ci(summary.online)
        if key in walls:
            summary.median_wall_seconds = round(float(np.median(walls[key])), 4)
        if key in solved_at:
            summary.median_solved_at_steps = float(np.median(solved_at[key]))
        if key in texts:
            summary.curve = learning_curve(texts[key])
    return list(groups.values())


def y_limits(curves: list[Any], bands: bool) -> tuple[float, float] | None:
    """Y limits that leave out a deep start (the cliff's first episodes: -2000 against -13 later)
    when it would squash everything after it into a line; None: the full range is fine."""
    def values(curve: Any, start: int) -> list[float]:
        series = (curve.mean, curve.low, curve.high) if bands else (curve.mean,)
        return [v for line in series for v in line[start:]]

    every = [v for c in curves for v in values(c, 0)]
    later = [v for c in curves for v in values(c, len(c.mean) // 10)]  # from a tenth of the steps on
    low, high = min(later), max(every)
    if min(every) >= low - (high - low):
        return None
    return low - 0.1 * (high - low or 1.0), high + 0.05 * (high - low or 1.0)
