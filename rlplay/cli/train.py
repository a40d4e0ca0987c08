"""``rlplay train``: headless training with a progress bar, metrics file, save and evaluation."""

from __future__ import annotations

import json
import signal
import sys
import threading
import time
from contextlib import nullcontext
from typing import Any

from rlplay.core.run.session import Session
from rlplay.core.run.training import RunSpec, run_training


def run(args: Any) -> int:
    from rlplay.cli.flags import run_spec

    spec = run_spec(args.scene, args)
    return train(args, spec, spec.session())


def train(args: Any, spec: RunSpec, session: Session) -> int:
    stop = threading.Event()
    previous = signal.getsignal(signal.SIGINT)

    def on_sigint(signum, frame):  # first Ctrl-C: stop cleanly at the next check; second: abort
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set()

    episodes, steps = spec.budget(session.scene)
    progress = None if args.quiet else _Progress(session, episodes, steps)
    board = _tensorboard(args, spec, session)

    def episode_done(record: Any) -> None:
        if progress is not None:
            progress.tick(record)
        if board is not None:
            board.row(record.to_json())

    signal.signal(signal.SIGINT, on_sigint)
    try:
        with progress or nullcontext():
            summary = run_training(spec, session, metrics=args.metrics, save=args.save, stop=stop,
                                   on_episode=episode_done,
                                   on_eval=(lambda r: board.row(r.to_json())) if board is not None else None)
    finally:
        signal.signal(signal.SIGINT, previous)
        if board is not None:
            board.close()
    if "error" in summary:
        print(f"error: {summary['error']}", file=sys.stderr)
    if args.json:
        print(json.dumps(summary))
    else:
        _print_summary(summary, args)
    if "error" in summary:
        return 1
    return 130 if summary["interrupted"] else 0


def _tensorboard(args: Any, spec: RunSpec, session: Session) -> Any:
    """The TensorBoard run for ``--tensorboard DIR``, named by the run: ``q-learning,alpha=0.5,seed=0``."""
    folder = getattr(args, "tensorboard", None)
    if not folder:
        return None
    from rlplay.core.run.tensorboard import TensorBoardRun, run_name

    return TensorBoardRun(folder, run_name({"algo": session.algo, **{name: value for name, _, value in spec.settings},
                                             "seed": session.seed}))


def _print_summary(s: dict, args: Any) -> None:
    out = [f"{s['scene']} · {s['algo']} · seed {s['seed']}" + ("  (stopped by Ctrl-C)" if s["interrupted"] else "")]
    out.append(f"trained {s['episodes']:,} episodes, {s['steps']:,} steps in {s['wall_seconds']:.2f} s"
               + (f" ({s['steps_per_second']:,.0f} steps/s)" if s["steps_per_second"] else ""))
    if s["mean_return_last_100"] is not None:
        out.append(f"mean return, last 100 episodes: {s['mean_return_last_100']:.2f}")
    if s["evaluations"]:
        best = f"best {s['best_eval_mean_return']:.2f} at {s['best_at_steps']:,} steps"
        solved = f"; solved at {s['solved_at_steps']:,} steps" if s["solved_at_steps"] is not None else (
            f"; never reached {s['solved']:g}" if s["solved"] is not None else "")
        out.append(f"{s['evaluations']} evaluations while training: {best}{solved}")
    if s["eval_episodes"]:
        which = " (the best evaluation's state)" if s["final_state"] == "best" else ""
        kind = "sampled evaluation (actions drawn from the policy)" if s.get("evaluation") == "sampled" else "greedy evaluation"
        out.append(f"{kind}, {s['eval_episodes']} fresh episodes{which}: mean return {s['eval_mean_return']:.2f}"
                   + (f" ({s['greedy_loop']})" if s.get("greedy_loop") else ""))
    if args.metrics:
        out.append(f"metrics: {args.metrics}")
    if args.save:
        out.append(f"saved: {args.save}" + (f" (the best evaluation's state, at {s['best_at_steps']:,} steps)" if s["final_state"] == "best" else ""))
    print("\n".join(out))


class _Progress:
    """A rich progress bar on stderr: episodes (or steps), steps/s, recent mean return."""

    def __init__(self, session: Session, episodes: int | None, steps: int | None) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
        )

        self.session = session
        self.by_steps = steps is not None  # a step budget is the one that usually ends the run
        self.progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
            TextColumn("{task.fields[rate]}"), TextColumn("{task.fields[mean]}"),
            console=Console(stderr=True), transient=False, refresh_per_second=8,
        )
        self.task = self.progress.add_task("steps" if self.by_steps else "episodes", total=steps if self.by_steps else episodes, rate="", mean="")
        self.t0 = time.perf_counter()
        self.last = 0.0

    def __enter__(self) -> "_Progress":
        self.progress.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self.tick(force=True)
        self.progress.__exit__(*exc)

    def tick(self, record: Any = None, force: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - self.last < 0.1:  # rich updates cost more than a tabular episode
            return
        self.last = now
        s = self.session
        mean = s.stats.mean_recent
        self.progress.update(
            self.task, completed=s.total_steps if self.by_steps else s.stats.episodes,
            rate=f"{s.total_steps / max(now - self.t0, 1e-9):,.0f} steps/s",
            mean=f"mean return {mean:.1f}" if mean is not None else "",
        )
