"""``rlplay train``: headless training with a progress bar, metrics file, save and evaluation."""

from __future__ import annotations

import json
import signal
import sys
import threading
import time
from contextlib import nullcontext
from typing import Any

from rlplay.core.errors import DivergenceError, RlplayError
from rlplay.core.metrics import EpisodeRecord
from rlplay.core.session import Session


def train(args: Any, session: Session) -> int:
    scene = session.scene
    # Either flag replaces the scene's budget; with neither, the scene's own.
    if args.episodes is None and args.steps is None:
        episodes, steps = scene.episodes, scene.steps
    else:
        episodes, steps = args.episodes, args.steps
    for flag, value in (("--episodes", episodes), ("--steps", steps), ("--eval-episodes", args.eval_episodes)):
        if value is not None and value < (0 if flag == "--eval-episodes" else 1):
            raise RlplayError(f"{flag}: expected a whole number >= {0 if flag == '--eval-episodes' else 1}, got {value}")
    eval_episodes = scene.eval_episodes if args.eval_episodes is None else args.eval_episodes

    if args.save:  # find out before training, not after, that the agent could not be kept
        import os

        folder = os.path.dirname(os.path.abspath(args.save))
        if not os.path.isdir(folder) or not os.access(folder, os.W_OK):
            raise RlplayError(f"--save {args.save}: cannot write to {folder}")
    stop = threading.Event()
    previous = signal.getsignal(signal.SIGINT)

    def on_sigint(signum, frame):  # first Ctrl-C: stop cleanly at the next check; second: abort
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set()

    signal.signal(signal.SIGINT, on_sigint)
    try:
        metrics = open(args.metrics, "w", encoding="utf-8") if args.metrics else None
    except OSError as exc:
        signal.signal(signal.SIGINT, previous)
        raise RlplayError(f"--metrics {args.metrics}: cannot write ({exc.strerror})") from None
    progress = None if args.quiet else _Progress(session, episodes, steps)
    diverged: DivergenceError | None = None

    def on_episode(record: EpisodeRecord) -> None:
        if metrics is not None:
            metrics.write(json.dumps(record.to_json()) + "\n")
        if progress is not None:
            progress.tick()

    t0 = time.perf_counter()
    try:
        with progress or nullcontext():
            session.run(stop, episodes=episodes, steps=steps, on_episode=on_episode, publish_hz=0)
    except DivergenceError as exc:
        diverged = exc
    finally:
        wall = time.perf_counter() - t0
        signal.signal(signal.SIGINT, previous)
        if metrics is not None:
            metrics.close()
    if args.save:
        session.save(args.save)
    interrupted = stop.is_set()
    returns = session.evaluate(eval_episodes) if eval_episodes and diverged is None else []
    summary = {
        "scene": scene.name, "algo": session.algo, "seed": session.seed,
        "episodes": session.stats.episodes, "steps": session.total_steps,
        "wall_seconds": round(wall, 4), "steps_per_second": round(session.total_steps / wall, 1) if wall > 0 else None,
        "mean_return_last_100": session.stats.mean_recent,
        "eval_episodes": len(returns), "eval_mean_return": sum(returns) / len(returns) if returns else None,
        "hyperparameters": session.hyperparameters(), "interrupted": interrupted,
    }
    if diverged is not None:
        summary["error"] = str(diverged)
        print(f"error: {diverged}", file=sys.stderr)
    if args.json:
        print(json.dumps(summary))
    else:
        _print_summary(summary, args)
    if diverged is not None:
        return 1
    return 130 if interrupted else 0


def _print_summary(s: dict, args: Any) -> None:
    out = [f"{s['scene']} · {s['algo']} · seed {s['seed']}" + ("  (stopped by Ctrl-C)" if s["interrupted"] else "")]
    out.append(f"trained {s['episodes']:,} episodes, {s['steps']:,} steps in {s['wall_seconds']:.2f} s"
               + (f" ({s['steps_per_second']:,.0f} steps/s)" if s["steps_per_second"] else ""))
    if s["mean_return_last_100"] is not None:
        out.append(f"mean return, last 100 episodes: {s['mean_return_last_100']:.2f}")
    if s["eval_episodes"]:
        out.append(f"greedy evaluation, {s['eval_episodes']} episodes: mean return {s['eval_mean_return']:.2f}")
    if args.metrics:
        out.append(f"metrics: {args.metrics}")
    if args.save:
        out.append(f"saved: {args.save}")
    print("\n".join(out))


class _Progress:
    """A rich progress bar on stderr: episodes (or steps), steps/s, recent mean return."""

    def __init__(self, session: Session, episodes: int | None, steps: int | None) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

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

    def tick(self, force: bool = False) -> None:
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
