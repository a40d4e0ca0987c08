"""Learning-curve figures for papers (matplotlib): the sweep table's statistics, drawn.

Each curve is one configuration over its seeds: the interquartile mean of the runs' returns per
bin of env steps (or episodes) with its 95% bootstrap interval as a band (``stats.iqm_band``,
the sweep table's IQM and interval per bin), the greedy evaluations as points (their IQM over
seeds), and the world's exact optimum and the scene's solved level as lines. The runs come from
sweep folders (a curve per configuration), folders of metrics files such as ``race --metrics``
(grouped by file name without ``__seed=N``) or single metrics files (a curve each).
matplotlib is the optional ``plot`` extra.
"""

from __future__ import annotations

import io
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rlplay.core.errors import RlplayError
from rlplay.core.sweep.grid import config_labels
from rlplay.core.sweep.stats import Curve, binned_returns, iqm, iqm_band, y_limits
from rlplay.core.paths import write_atomic
from rlplay.core.sweep.store import IDENTITY, SweepDir

INSTALL_HINT = "pip install 'rlplay[plot]'"
FORMATS = (".png", ".svg", ".pdf")
_SEED = re.compile(r"__seed=\d+$")


@dataclass
class RunGroup:
    """The runs of one curve: their metrics files' text, and the lines their records know of."""

    label: str
    texts: list[str] = field(default_factory=list)
    solved: float | None = None
    optimum: float | None = None


def load_groups(paths: list[str]) -> list[RunGroup]:
    """Curves from sweep folders, folders of metrics files and metrics files; RlplayError naming a bad one."""
    groups: dict[str, RunGroup] = {}
    for path in paths:
        p = Path(path)
        if (p / IDENTITY).is_file():
            store = SweepDir(p)
            for record in store.records().values():
                text = store.metrics_text(record)
                if text is None or "error" in record:
                    continue
                labels = config_labels(record["labels"])
                label = " ".join([str(labels.pop("algo"))] + [f"{k}={v}" for k, v in labels.items()])
                group = groups.setdefault(f"{p}:{label}", RunGroup(label))
                group.texts.append(text)
                group.solved = record.get("solved", group.solved)
                group.optimum = record.get("optimal_start_value", group.optimum)
        elif p.is_dir():
            files = sorted(p.glob("*.jsonl"))
            if not files:
                raise RlplayError(f"{path}: no sweep.json and no metrics files (*.jsonl) in it")
            for file in files:
                label = _SEED.sub("", file.stem)
                groups.setdefault(f"{p}:{label}", RunGroup(label)).texts.append(_read(file))
        elif p.is_file():
            groups[str(p)] = RunGroup(p.stem, [_read(p)])
        else:
            raise RlplayError(f"{path}: no such file or folder")
    out = [g for g in groups.values() if g.texts]
    if not out:
        raise RlplayError(f"{' '.join(paths)}: no finished runs with metrics to plot")
    return out


def _read(path: Path) -> str:
    try:
        text = path.read_text(encoding="utf-8")
        for line in text.splitlines()[:1]:
            if line.strip() and "steps" not in json.loads(line):
                raise ValueError("no steps")
    except (OSError, ValueError) as exc:
        raise RlplayError(f"{path}: not a metrics file written by --metrics ({exc})") from None
    return text


def evaluation_points(texts: list[str], x: str) -> tuple[np.ndarray, np.ndarray]:
    """(x, IQM over runs) of the k-th evaluation of every run, for each k all runs reached."""
    per_run = []
    for text in texts:
        rows = [json.loads(line) for line in text.splitlines() if line.strip()]
        per_run.append([(r["steps"] if x == "steps" else r["episodes"], r["mean_return"]) for r in rows if "eval" in r])
    count = min((len(r) for r in per_run), default=0)
    if not count:
        return np.array([]), np.array([])
    xs = np.array([np.mean([run[k][0] for run in per_run]) for k in range(count)])
    ys = np.array([iqm([run[k][1] for run in per_run]) for k in range(count)])
    return xs, ys


def check_output(out: str, flag: str = "--out") -> None:
    """Before anything runs: a figure's file type, its folder, and matplotlib."""
    if os.path.splitext(out)[1].lower() not in FORMATS:
        raise RlplayError(f"{flag} {out}: expected a file ending in {', '.join(FORMATS)}")
    folder = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(folder):
        raise RlplayError(f"{flag} {out}: no folder {folder}")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise RlplayError(f"{flag} {out}: matplotlib is not installed; {INSTALL_HINT}") from None


def plot(groups: list[RunGroup], out: str, *, x: str = "steps", smooth: int = 1, title: str | None = None,
         solved: float | None = None, optimum: float | None = None) -> str:
    """Write the figure to ``out`` (.png, .svg or .pdf, atomically); the path written."""
    check_output(out)
    import matplotlib

    matplotlib.use("Agg")  # files only: no window, no display needed
    import matplotlib.pyplot as plt

    style = {"font.size": 9, "axes.spines.top": False, "axes.spines.right": False, "axes.grid": True,
             "grid.alpha": 0.3, "legend.frameon": False, "savefig.dpi": 200, "figure.figsize": (6.0, 3.6)}
    with plt.rc_context(style):
        fig, ax = plt.subplots()
        drawn, tops = [], []  # tops: the evaluations, which the y range must show too
        for i, group in enumerate(groups):
            colour = f"C{i % 10}"
            binned = binned_returns(group.texts, x=x, smooth=smooth)
            if binned is None:
                continue
            ends, grid = binned
            centre, low, high = iqm_band(grid)
            ax.plot(ends, centre, color=colour, lw=1.5, label=f"{group.label} ({len(grid)} seeds)")
            drawn.append(Curve(tuple(ends), tuple(centre), tuple(centre if low is None else low),
                               tuple(centre if high is None else high), len(grid)))
            if low is not None:
                ax.fill_between(ends, low, high, color=colour, alpha=0.2, lw=0)
            ex, ey = evaluation_points(group.texts, x)
            tops += list(ey)
            if len(ex):
                ax.plot(ex, ey, "o", color=colour, ms=3.5, mfc="white", mew=1.0)
        lines = [(optimum if optimum is not None else next((g.optimum for g in groups if g.optimum is not None), None),
                  "optimum", "0.2", "-", 2),
                 (solved if solved is not None else next((g.solved for g in groups if g.solved is not None), None),
                  "solved", "0.45", "--", -2)]
        if lines[0][0] is not None and lines[0][0] == lines[1][0]:  # one line, both names
            lines = [(lines[0][0], "optimum = solved", "0.2", "-", 2)]
        for value, name, colour, dash, offset in lines:  # offset: the label above (+) or below (-) its line
            if value is not None:
                ax.axhline(value, color=colour, lw=0.9, ls=dash, zorder=0)
                ax.annotate(f"{name} {value:g}", (0.0, value), xycoords=("axes fraction", "data"),
                            xytext=(3, offset), textcoords="offset points", ha="left",
                            va="bottom" if offset > 0 else "top", fontsize=7,
                            color=colour)
        clip = y_limits(drawn, bands=True) if drawn else None
        if clip is not None:  # a deep start (the cliff's first episodes) would flatten the rest
            marks = [v for v, *_ in lines if v is not None] + tops
            high = max([clip[1], *marks])
            ax.set_ylim(clip[0], high + 0.04 * (high - clip[0]))
        ax.set_xlabel("env steps" if x == "steps" else "episodes")
        ax.set_ylabel("return" + (f" (moving mean of {smooth} episodes)" if smooth > 1 else ""))
        ax.set_title(title or "return: IQM over seeds, 95% bootstrap CI; points: greedy evaluations", fontsize=9)
        ax.legend(fontsize=8, loc="lower right")
        fig.tight_layout()
        buffer = io.BytesIO()
        fig.savefig(buffer, format=os.path.splitext(out)[1].lower()[1:])
        plt.close(fig)
    write_atomic(Path(out), buffer.getvalue())
    return out


def reference_lines(ref: Any) -> tuple[float | None, float | None]:
    """A scene's (a name, a path or a Scene) solved level and, where it has a model, its exact optimum."""
    from rlplay.core.run.session import Session
    from rlplay.core.world.scenes import load_scene

    session = Session(load_scene(ref) if isinstance(ref, str) else ref)
    try:
        found = session.optimum()
        return session.scene.solved, found.best_return if found is not None else None
    finally:
        session.close()
