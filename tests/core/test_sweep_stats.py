"""The sweep's statistics: IQM and its bootstrap interval (scipy), the fallback without scipy, and
learning curves from metrics files."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest
from scipy.stats import trim_mean

from rlplay.core.sweep import stats
from rlplay.core.sweep.grid import SweepSpec, run_id


def test_iqm_is_the_mean_of_the_middle_half():
    values = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 100.0]
    assert stats.iqm(values) == pytest.approx(4.5) == trim_mean(values, 0.25)
    assert stats.iqm([]) is None


def test_the_interval_is_reproducible_and_holds_the_iqm():
    rng = np.random.default_rng(7)
    values = list(rng.normal(10, 3, size=12))
    low, high = stats.iqm_ci(values)
    assert (low, high) == stats.iqm_ci(values)  # a fixed bootstrap seed: the same runs print the same CI
    assert low < stats.iqm(values) < high
    assert stats.iqm_ci([1.0]) is None and stats.iqm_ci([]) is None
    assert stats.iqm_ci([-13.0] * 5) == (-13.0, -13.0)


def test_without_scipy_the_iqm_stays_and_the_interval_goes(monkeypatch):
    values = [3.0, -1.0, 8.0, 2.5, 7.0, 0.5, 4.0]
    with_scipy = stats.iqm(values)
    monkeypatch.setitem(sys.modules, "scipy", None)
    monkeypatch.setitem(sys.modules, "scipy.stats", None)
    assert not stats.has_scipy()
    assert stats.iqm(values) == pytest.approx(with_scipy)
    assert stats.iqm_ci(values) is None


def _metrics(rows: list[tuple[int, float]], evals: bool = True) -> str:
    lines = [json.dumps({"episode": i + 1, "return": ret, "length": 1, "epsilon": 0.1, "steps": steps, "terminated": True})
             for i, (steps, ret) in enumerate(rows)]
    if evals:
        lines.insert(1, json.dumps({"eval": 1, "steps": 15, "mean_return": 1e9}))  # never part of the curve
    return "\n".join(lines) + "\n"


def test_learning_curve_bins_returns_by_steps_and_bands_over_runs():
    a = _metrics([(10, 0.0), (20, 1.0), (30, 2.0), (40, 3.0)])
    b = _metrics([(10, 2.0), (20, 3.0), (30, 4.0), (40, 5.0), (50, 9.0)], evals=False)
    curve = stats.learning_curve([a, b], points=4)
    assert curve.runs == 2 and curve.steps == (10.0, 20.0, 30.0, 40.0)  # up to where the shorter run ends
    assert curve.mean == (1.0, 2.0, 3.0, 4.0)
    assert all(lo <= m <= hi for lo, m, hi in zip(curve.low, curve.mean, curve.high))
    assert curve.low[0] == pytest.approx(0.5) and curve.high[0] == pytest.approx(1.5)
    gaps = stats.learning_curve([_metrics([(5, 1.0), (40, 3.0)], evals=False)], points=4)
    assert gaps.mean == (1.0, 1.0, 1.0, 3.0)  # bins no episode ended in keep the last value
    assert stats.learning_curve([""]) is None


def test_summaries_group_runs_by_configuration_and_count_failures():
    spec = SweepSpec.from_scene("cliff", algos=("sarsa", "q-learning"), seeds=(0, 1, 2))
    runs = spec.check()
    records = {}
    for spec_, score in zip(runs, [-17.0, -15.0, -19.0, -13.0, -13.0]):  # q-learning seed 2 never ran
        records[run_id(spec_.labels)] = {"eval_mean_return": score, "wall_seconds": 1.0, "solved_at_steps": None}
    records[run_id(runs[1].labels)] = {"error": "diverged"}
    sarsa, qlearning = stats.summarise(runs, records, solved=-13.0)
    assert sarsa.labels == {"algo": "sarsa"} and (sarsa.runs, sarsa.failed, sarsa.missing) == (2, 1, 0)
    assert sarsa.mean == -18.0 and sarsa.solved == 0 and sarsa.solve_rate == 0.0
    assert (qlearning.runs, qlearning.missing, qlearning.solved, qlearning.solve_rate) == (2, 1, 2, 1.0)
    assert qlearning.ci == (-13.0, -13.0) and qlearning.median_wall_seconds == 1.0
    (no_level,) = stats.summarise(runs[:3], records, solved=None)
    assert no_level.solved is None and no_level.solve_rate is None
