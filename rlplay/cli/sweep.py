"""``rlplay sweep``: a grid of ``rlplay train`` runs on a backend, then a table and a chart.

Ctrl-C once: nothing more is started, the runs in flight are cancelled (they run again with
``--resume``), every finished run stays in --out, and the summary covers those; exit 130.
Ctrl-C again: the workers are killed at once. Exit 1 if any run of the sweep failed.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import sys
import threading
from typing import Any

from rlplay.cli.flags import check_backend, sweep_spec
from rlplay.core.numbers import fixed
from rlplay.core.sweep.grid import run_id
from rlplay.core.sweep.local import default_workers
from rlplay.core.sweep.stats import (
    STATS_HINT,
    ConfigSummary,
    has_scipy,
    summarise,
    y_limits,
)
from rlplay.core.sweep.store import SweepDir

CSV_TAIL = ["runs", "failed", "mean", "iqm", "ci_low", "ci_high", "solve_rate", "median_solved_at_steps",
            "median_wall_seconds", "online_iqm", "online_ci_low", "online_ci_high"]
COLORS = ("blue+", "red+", "green+", "magenta+", "cyan+", "yellow+", "blue", "red", "green", "magenta")
MARKERS = "*+ox#@%&=$"  # when the chart can't be coloured (not a terminal), shapes tell lines apart


def run(args: Any) -> int:
    from rlplay.cli.stopping import run_stoppable

    return run_stoppable(_sweep, args, "finished runs")


def _sweep(args: Any, stop: threading.Event) -> int:
    from rlplay.core.sweep.runner import SweepResult, open_backend, run_sweep

    spec = sweep_spec(args)
    runs = spec.check()
    workers = default_workers() if args.workers is None else args.workers
    check_backend(args, workers)
    if args.plot:
        from rlplay.core.sweep.figure import check_output

        check_output(args.plot, "--plot")
    store = SweepDir(args.out)
    done = store.check(spec.identity(), resume=args.resume)  # nothing written until the backend is up
    todo = [r for r in runs if run_id(r.labels) not in done]
    progress = _Progress(len(runs), len(runs) - len(todo), quiet=args.quiet)
    on_record = _logging(args, store, progress.record)
    result, backend = SweepResult(), None
    try:
        with progress:
            if todo:
                backend = open_backend(args.backend, min(workers, len(todo)), args.ray_address)
                store.create(spec.identity())
                result = run_sweep(todo, backend, store, stop=progress.watch(stop), on_record=on_record)
        if backend is not None:
            backend.close()
    except BaseException:  # a second Ctrl-C, a bad --ray-address, a bug: no worker may outlive us
        if backend is not None:
            backend.close(abort=True)
        raise
    if result.stopped:
        print(f"stopped by Ctrl-C: {len(result.cancelled)} runs in flight cancelled, {result.not_started} not started"
              f" (they run with --resume); {len(result.recorded)} finished runs kept in {args.out}", file=sys.stderr)

    scene = spec.scene()
    records = store.records()
    summaries = summarise(runs, records, scene.solved, store.metrics_text)
    settings = [name for name, _, _ in spec.sets]
    store.write_summary(["algo", *settings, *CSV_TAIL], (_csv_row(s, settings) for s in summaries))
    failed = sum(s.failed for s in summaries)
    if args.plot:
        from rlplay.core.sweep.figure import load_groups, plot

        print(f"figure: {plot(load_groups([args.out]), args.plot)}", file=sys.stderr)
    if args.json:
        print(json.dumps({"scene": scene.name, "out": args.out, "runs": len(runs),
                          "finished": sum(s.runs + s.failed for s in summaries), "failed": failed,
                          "interrupted": result.stopped, "solved": scene.solved,
                          "configurations": [s.to_json() for s in summaries]}))
    else:
        eval_episodes = scene.eval_episodes if args.eval_episodes is None else args.eval_episodes
        _report(summaries, scene, settings, len(runs), eval_episodes, args.out)
    if result.stopped:
        return 130
    return 1 if failed else 0


def _logging(args: Any, store: SweepDir, then: Any) -> Any:
    """``then`` for each finished run, after logging it for TensorBoard with ``--tensorboard DIR``."""
    if not args.tensorboard:
        return then
    from rlplay.core.run.tensorboard import check_available, log_metrics

    check_available(args.tensorboard)

    def on_record(record: dict) -> None:
        text = store.metrics_text(record)
        if text is not None:
            log_metrics(args.tensorboard, record["labels"], text)
        then(record)

    return on_record


# --- the report ------------------------------------------------------------------------------
def _csv_row(s: ConfigSummary, settings: list[str]) -> list[Any]:
    low, high = s.ci if s.ci else (None, None)
    online_low, online_high = s.online_ci if s.online_ci else (None, None)
    return [s.labels["algo"], *(s.labels[name] for name in settings), s.runs, s.failed, s.mean, s.iqm, low, high,
            s.solve_rate, s.median_solved_at_steps, s.median_wall_seconds, s.online_iqm, online_low, online_high]


def _report(summaries: list[ConfigSummary], scene: Any, settings: list[str], total: int, eval_episodes: int,
            out: str) -> None:
    from rich import box
    from rich.console import Console
    from rich.table import Table

    console = Console()
    if not console.is_terminal:  # a file or a pipe: no width to fit, so never cut a number short
        console = Console(width=max(console.width, 160))
    solved = scene.solved is not None
    any_failed = any(s.failed for s in summaries)
    table = Table(title=f"{scene.name} · {total} runs", box=box.SIMPLE_HEAD, header_style="bold", pad_edge=False,
                  collapse_padding=True)
    for name in ("algo", *settings):
        table.add_column(name, no_wrap=True)
    for name in ("runs", *(["failed"] if any_failed else []), "mean", "IQM", "IQM 95% CI",
                 *(["solved", "solved at"] if solved else []), "online IQM", "online 95% CI", "wall s"):
        table.add_column(name, justify="right", no_wrap=True)
    for s in summaries:
        row = [s.labels["algo"], *(str(s.labels[name]) for name in settings), str(s.runs),
               *([str(s.failed)] if any_failed else []), _num(s.mean), _num(s.iqm),
               f"[{_num(s.ci[0])}, {_num(s.ci[1])}]" if s.ci else "—"]
        if solved:
            row += [f"{s.solved}/{s.runs + s.failed}" if s.runs + s.failed else "—",
                    f"{s.median_solved_at_steps:,.0f}" if s.median_solved_at_steps is not None else "—"]
        row += [_num(s.online_iqm), f"[{_num(s.online_ci[0])}, {_num(s.online_ci[1])}]" if s.online_ci else "—",
                _num(s.median_wall_seconds)]
        table.add_row(*row)
    console.print(table)
    notes = [f"score: each run's greedy evaluation after training, the mean return of {eval_episodes} episodes"
             + (f"; solved: score ≥ {scene.solved:g}" if solved else "") if eval_episodes
             else "no scores: --eval-episodes 0 skips the evaluation after training"]
    if solved:
        notes.append("solved at: median env steps to the first evaluation that reached it (with --eval-every)")
    notes.append("online: each run's mean return over its last 100 training episodes, exploring")
    notes.append("wall s: median seconds of training per run")
    console.print("\n".join(notes), style="dim", highlight=False)
    missing = sum(s.missing for s in summaries)
    if missing:
        console.print(f"{missing} of {total} runs have not run yet: carry on with --resume")
    if not has_scipy():
        console.print(f"no confidence intervals: they need scipy ({STATS_HINT})")
    chart = _chart(summaries, settings, console.is_terminal)
    if chart:
        console.print()
        console.print(chart, markup=False, highlight=False, soft_wrap=True)
    console.print(f"results: {os.path.join(out, 'summary.csv')}, {os.path.join(out, 'runs.jsonl')}")


def _num(value: float | None) -> str:
    return fixed(value, 2, none="—")


def _chart(summaries: list[ConfigSummary], settings: list[str], colour: bool) -> str | None:
    """Each configuration's mean return over seeds against env steps, with a dotted 25–75% band."""
    curves = [(s, s.curve) for s in summaries if s.curve is not None]
    if not curves:
        return None
    import plotext as plt

    plt.clear_figure()
    width = min(shutil.get_terminal_size((100, 24)).columns, 120)
    plt.plotsize(width, 22)
    plt.theme("clear")
    bands = len(curves) <= 4  # more than that many bands hide the lines
    for i, (s, curve) in enumerate(curves):
        name = " ".join([s.labels["algo"], *(f"{k}={s.labels[k]}" for k in settings)])
        color = COLORS[i % len(COLORS)] if colour else None
        x = list(curve.steps)
        if bands and curve.runs > 1:
            for band in (curve.low, curve.high):
                plt.plot(x, list(band), marker="dot", color=color)
        plt.plot(x, list(curve.mean), marker="hd" if colour else MARKERS[i % len(MARKERS)], color=color,
                 label=f"{name} ({curve.runs} seeds)")
    plt.title("mean return over seeds" + (", dotted: 25–75%" if bands else ""))
    clip = y_limits([c for _, c in curves], bands)
    if clip is not None:
        plt.ylim(*clip)
        plt.ylabel(f"y cut at {clip[0]:.4g}")
    plt.xlabel("env steps")
    text = plt.build()
    plt.clear_figure()
    return text if colour else re.sub(r"\x1b\[[0-9;]*m", "", text)


class _Progress:
    """A rich progress bar over runs on stderr (done / total, ETA, failures); failures as lines."""

    def __init__(self, total: int, done: int, quiet: bool) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeRemainingColumn,
        )

        self.console = Console(stderr=True)
        self.failed = 0
        self.bar = None if quiet else Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("eta"),
            TimeRemainingColumn(), TextColumn("{task.fields[failed]}"), console=self.console, refresh_per_second=4)
        if self.bar is not None:
            self.task = self.bar.add_task("runs", total=total, completed=done, failed="")

    def __enter__(self) -> "_Progress":
        if self.bar is not None:
            self.bar.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.bar is not None:
            self.bar.__exit__(*exc)

    def record(self, record: dict) -> None:
        if "error" in record:
            self.failed += 1
            self.console.print(f"run {record['run_id']} failed: {record['error']}", markup=False, highlight=False)
        if self.bar is not None:
            self.bar.update(self.task, advance=1, failed=f"{self.failed} failed" if self.failed else "")

    def watch(self, stop: threading.Event):
        """``stop`` for the runner, saying on the bar when stopping has begun."""
        said = False

        def stopped() -> bool:
            nonlocal said
            if stop.is_set() and not said:
                said = True
                if self.bar is not None:
                    self.bar.update(self.task, description="stopping (Ctrl-C again aborts)")
            return stop.is_set()

        return stopped
