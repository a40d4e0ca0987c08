"""A race's worker process: it trains its share of the race's runs and reports compact updates.

Each run is the session its :class:`~rlplay.core.run.training.RunSpec` builds, stepped exactly as
``rlplay train`` steps it (``Session.run`` with the run's budget), so a run's metrics equal
``rlplay train``'s for that seed, byte for byte. The worker trains its runs in turn, a slice of
about 5 ms each, and between slices reads its commands (train, pause, hand steps, settings,
which seed's world to send) and, at most ~30 times a second, sends what changed: new return
buckets, evaluations, markers, counters, and the world of the seeds being watched. Every wait and
every slice checks for commands, so a pause or a quit is seen within a slice.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import replace
from typing import Any, Callable

from rlplay.core.errors import DivergenceError
from rlplay.core.race import processes
from rlplay.core.run.evaluation import EvalRecord
from rlplay.core.run.greedy_path import greedy_loop
from rlplay.core.run.metrics import EpisodeRecord
from rlplay.core.run.session import Session
from rlplay.core.run.training import RunSpec

PUBLISH_PERIOD = 1 / 30  # seconds between two updates while training
VIEW_PERIOD = 0.2  # seconds between two copies of a watched seed's world while training
SLICE = 0.005  # seconds of training per run before the next one gets its turn
MAX_SLICE_STEPS = 20_000
NICE = 10  # workers yield the CPU to the process that draws: training flat out never starves the UI


class _Run:
    """One run in this worker: its session, its budget and what the parent has been sent of it."""

    def __init__(self, index: int, spec: RunSpec, metrics: str | None) -> None:
        self.index, self.spec = index, spec
        self.session: Session = spec.session()
        self.episodes_left, self.steps_left = spec.budget(self.session.scene)
        self.done = self.episodes_left == 0 or self.steps_left == 0
        self.final_eval: float | None = None
        self.final_loop = False  # the final greedy policy walks in a circle (a world without chance)
        self.error: str | None = None
        self.chunk = 64  # steps per slice, adapted to this run's speed
        self.sent_bucket, self.sent_buckets, self.sent_evals, self.sent_markers = 0, 0, 0, ()
        self.written_evals = 0
        self.out = None
        if metrics:
            self.out = open(metrics, "w", encoding="utf-8")

    # --- metrics file, as rlplay train --metrics writes it ------------------------------------
    def episode(self, record: EpisodeRecord) -> None:
        if self.episodes_left is not None:
            self.episodes_left -= 1
        if self.out is not None:
            self.out.write(json.dumps(record.to_json()) + "\n")

    def evaluated(self, record: EvalRecord) -> None:
        self.written_evals = record.index
        if self.out is not None:
            self.out.write(json.dumps(record.to_json()) + "\n")

    def write_new_evals(self) -> None:
        for record in self.session.evaluations.records:
            if record.index > self.written_evals:
                self.evaluated(record)

    # --- training -------------------------------------------------------------------------
    def train_slice(self, stop: Callable[[], bool]) -> None:
        """About SLICE seconds of training, stopping at the budget (and then evaluating, as train does)."""
        steps = self.chunk if self.steps_left is None else min(self.chunk, self.steps_left)
        t0 = time.perf_counter()
        try:
            done = self.session.run(stop, episodes=self.episodes_left, steps=steps, on_episode=self.episode,
                                    on_eval=self.evaluated, publish_hz=0)
        except DivergenceError as exc:
            self.fail(str(exc))
            return
        elapsed = time.perf_counter() - t0
        if self.steps_left is not None:
            self.steps_left -= done
        if done and elapsed > 0:
            self.chunk = max(1, min(MAX_SLICE_STEPS, int(done / elapsed * SLICE)))
        if self.episodes_left == 0 or self.steps_left == 0 or self.session.evaluations.stop_now:
            self.finish()

    def hand(self, kind: str) -> None:
        """One step (``n``) or one episode (``e``) by hand, past the budget too."""
        try:
            if kind == "step":
                result = self.session.step()
                if result.episode is not None:
                    self.episode(result.episode)
                self.write_new_evals()
            else:
                self.session.run(episodes=1, on_episode=self.episode, on_eval=self.evaluated, publish_hz=0)
        except DivergenceError as exc:
            self.fail(str(exc))
            return
        if not self.done and self.episodes_left is not None and self.episodes_left <= 0:
            self.finish()

    def finish(self) -> None:
        """The budget is spent: keep the best state if asked, then the final greedy evaluation."""
        self.done = True
        session = self.session
        if session.evaluations.plan.keep_best:
            session.restore_best()
        n = session.scene.eval_episodes if self.spec.eval_episodes is None else self.spec.eval_episodes
        returns = session.evaluate(n) if n else []
        self.final_eval = sum(returns) / len(returns) if returns else None
        self.final_loop = greedy_loop(session) is not None
        self.close_file()

    def fail(self, error: str) -> None:
        self.done, self.error = True, error
        self.close_file()

    def close_file(self) -> None:
        if self.out is not None:
            self.out.close()
            self.out = None

    # --- what the parent is sent ----------------------------------------------------------
    def update(self, with_view: bool) -> dict[str, Any]:
        """What changed since the last update: a few numbers and the new return buckets."""
        session, stats = self.session, self.session.stats
        history = stats.history
        start = 0 if history.bucket != self.sent_bucket else max(self.sent_buckets - 1, 0)
        ends, means = history.points()
        self.sent_bucket, self.sent_buckets = history.bucket, len(means)
        evals = session.evaluations
        new_evals = [(r.index, r.episodes, r.mean) for r in evals.records if r.index > self.sent_evals]
        self.sent_evals = evals.count
        update: dict[str, Any] = {
            "run": self.index, "episodes": stats.episodes, "steps": session.total_steps,
            "bucket": history.bucket, "start": start, "means": means[start:],
            "last_end": ends[-1] if ends else 0, "recent": stats.mean_recent, "evals": new_evals,
            "solved_at": evals.solved_at_steps, "done": self.done, "final_eval": self.final_eval,
            "final_loop": self.final_loop,
            "error": self.error, "hyperparameters": session.hyperparameters(),
        }
        markers = tuple(stats.markers)
        if markers != self.sent_markers:
            update["markers"] = self.sent_markers = markers
        if with_view:
            update["view"] = world_view(session)
        return update


def world_view(session: Session) -> dict[str, Any]:
    """What a race's world draws of a session (values, arrows, ...), without the Q-table it does not."""
    view = replace(session.agent.view(session.obs), q_table=None, current={}, stats={})
    return {"obs": session.obs, "trail": tuple(session.trail), "view": view}


def work(worker: int, runs: list[tuple[int, RunSpec, str | None]], commands: Any, results: Any) -> None:
    """The worker process's main: build its runs (index, spec, metrics file), then obey commands."""
    processes.quiet(NICE)  # whatever goes wrong is sent, not printed
    results.cancel_join_thread()  # never hang on exit flushing updates nobody will read
    try:
        _work(worker, runs, commands, results)
    except Exception as exc:  # noqa: BLE001 - reported, not raised: the parent says what went wrong
        results.put(("error", worker, f"race worker {worker}: {type(exc).__name__}: {exc}"))
        results.close()
        results.join_thread()  # the error reaches the parent before the process ends
    # Files are closed and nothing else needs tidying: skip the interpreter's slow teardown, so
    # quitting the app is never kept waiting on it.
    os._exit(0)


def _work(worker: int, runs: list[tuple[int, RunSpec, str | None]], commands: Any, results: Any) -> None:
    mine = [_Run(index, spec, metrics) for index, spec, metrics in runs]
    watched: set[int] = set()
    training = False
    last_publish = last_view = 0.0
    pending = commands.poll  # a command waiting: stop the slice and read it

    def publish(force_view: bool) -> None:
        nonlocal last_publish, last_view
        now = time.perf_counter()
        with_view = force_view or now - last_view >= VIEW_PERIOD
        results.put(("update", worker, [run.update(with_view and run.index in watched) for run in mine]))
        last_publish = now
        if with_view:
            last_view = now

    publish(True)
    try:
        while True:
            busy = training and any(not run.done for run in mine)
            if commands.poll(0 if busy else 0.05):
                command, *args = commands.recv()
                if command == "close":
                    return
                if command == "train":
                    training = True
                elif command == "pause":
                    training = False
                    publish(True)
                elif command in ("step", "episode"):
                    for run in mine:
                        if not run.error:
                            run.hand(command)
                    publish(True)
                elif command == "set":
                    indices, name, value = args
                    for run in mine:
                        if run.index in indices:
                            run.session.set_hyperparameter(name, value)
                            run.session.publish()  # between two steps here: apply it now, marker and all
                    publish(False)
                elif command == "watch":
                    watched = set(args[0])
                    publish(True)
                elif command == "sync":  # everything asked before this is done and sent
                    publish(True)
                    results.put(("synced", worker, args[0]))
                continue
            if busy:
                for run in mine:
                    if not run.done:
                        run.train_slice(pending)
                        # Checked after every slice, not every round: a round of many seeds is long.
                        if run.done or time.perf_counter() - last_publish >= PUBLISH_PERIOD:
                            publish(run.done)  # a run at its budget: the last of it is sent at once
                    if pending():
                        break
    finally:
        for run in mine:
            run.close_file()
            run.session.close()
