"""What ``rlplay tune`` shows: the best trials, the best settings, their importances, the history."""

from __future__ import annotations

import re
import shutil
from pathlib import Path
from typing import Any


def _done(study: Any) -> list[Any]:
    from optuna.trial import TrialState

    return [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.COMPLETE]


def _fmt(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def best_table(spec: Any, study: Any, rows: int) -> Any:
    from rich import box
    from rich.table import Table

    table = Table(title=f"best trials ({spec.objective} score: IQM over {spec.seeds} seeds)", box=box.SIMPLE_HEAD,
                  header_style="bold", pad_edge=False)
    names = [d.name for d in spec.space]
    for name in ("trial", *names, "score", "seeds' scores"):
        table.add_column(name, justify="right", no_wrap=True)
    for t in sorted(_done(study), key=lambda t: -t.value)[:rows]:
        scores = t.user_attrs.get("scores", [])
        table.add_row(str(t.number), *(_fmt(t.params.get(n)) for n in names), f"{t.value:.2f}",
                      " ".join(f"{s:.0f}" for s in scores))
    return table


def importances(study: Any) -> dict[str, float]:
    """Optuna's own importances (``get_param_importances``, its default evaluator); empty with fewer
    than two finished trials."""
    import warnings

    import optuna

    if len(_done(study)) < 2:
        return {}
    try:
        with warnings.catch_warnings():  # few trials: Optuna warns that its quantiles coincide
            warnings.simplefilter("ignore")
            return dict(optuna.importance.get_param_importances(study))
    except (RuntimeError, ValueError):  # e.g. every trial drew the same value
        return {}


def summary(spec: Any, study: Any, best: Path | None) -> dict[str, Any]:
    from optuna.trial import TrialState

    done = _done(study)
    states = [t.state for t in study.get_trials(deepcopy=False)]
    return {"scene": spec.base.scene_text.name, "algo": spec.base.algo, "trials": len(states), "complete": len(done),
            "pruned": states.count(TrialState.PRUNED), "failed": states.count(TrialState.FAIL),
            "best_trial": study.best_trial.number if done else None,
            "best_value": study.best_value if done else None,
            "best_params": dict(study.best_trial.params) if done else None,
            "importances": importances(study), "best_toml": str(best) if best else None,
            "history": [[t.number, t.value] for t in done]}


def report(spec: Any, study: Any, best: Path | None) -> None:
    from rich.console import Console

    console = Console()
    s = summary(spec, study, best)
    console.print(best_table(spec, study, 10))
    console.print(f"{s['trials']} trials: {s['complete']} complete, {s['pruned']} pruned, {s['failed']} failed",
                  highlight=False)
    if s["best_params"] is None:
        console.print("no trial finished: nothing to report")
        return
    settings = ", ".join(f"{k} = {_fmt(v)}" for k, v in s["best_params"].items())
    console.print(f"best: trial {s['best_trial']}, score {s['best_value']:.2f}: {settings}", highlight=False)
    if s["importances"]:
        console.print("importance (Optuna's get_param_importances): "
                      + ", ".join(f"{k} {v:.2f}" for k, v in s["importances"].items()), highlight=False)
    chart = history_chart(s["history"], console.is_terminal)
    if chart:
        console.print(chart, markup=False, highlight=False, soft_wrap=True)
    if best:
        console.print(f"best settings: {best} (rlplay train {best})", highlight=False)


def history_chart(history: list[list[float]], colour: bool) -> str | None:
    """Each trial's score and the best so far, against the trial number (plotext)."""
    if len(history) < 2:
        return None
    import plotext as plt

    numbers = [n for n, _ in history]
    values = [v for _, v in history]
    best = [max(values[: i + 1]) for i in range(len(values))]
    plt.clear_figure()
    plt.plotsize(min(shutil.get_terminal_size((100, 24)).columns, 100), 16)
    plt.theme("clear")
    plt.scatter(numbers, values, marker="dot" if colour else "*", label="trial score")
    plt.plot(numbers, best, marker="hd" if colour else "+", label="best so far")
    plt.title("optimisation history")
    plt.xlabel("trial")
    text = plt.build()
    plt.clear_figure()
    return text if colour else re.sub(r"\x1b\[[0-9;]*m", "", text)
