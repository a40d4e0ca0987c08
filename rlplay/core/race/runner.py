"""A race: contestants (an algorithm with its settings) on the same scene and the same seeds.

Every contestant × seed is its own run, exactly the ``rlplay train`` run with that seed (same
metrics, byte for byte: see :mod:`rlplay.core.race.worker`). The runs train in spawned worker
processes, dealt round-robin so each worker holds a share of every contestant; a UI (or the
headless ``rlplay race``) sends commands and calls :meth:`Race.poll` to take in the workers'
compact updates. Nothing here trains in the calling process, and nothing imports Textual.
"""

from __future__ import annotations

import os
import queue
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from rlplay.core.errors import RlplayError
from rlplay.core.params import with_value
from rlplay.core.race import processes
from rlplay.core.race.contestants import Contestant
from rlplay.core.race.processes import CLOSE_TIMEOUT
from rlplay.core.race.table import Row
from rlplay.core.run.session import Session
from rlplay.core.run.training import RunSpec
from rlplay.core.sweep.grid import run_id
from rlplay.core.sweep.local import default_workers

MAX_MESSAGES = 400  # updates taken in by one poll: a slow frame never turns into a long one
MAX_EVALS = 2000  # evaluations kept per run


@dataclass
class RunState:
    """What the parent knows of one run, from its worker's updates."""

    contestant: int
    seed: int
    episodes: int = 0
    steps: int = 0
    bucket: int = 1  # episodes per return bucket (the worker's ReturnHistory)
    means: list[float] = field(default_factory=list)  # mean return per bucket, the last one maybe partial
    last_end: int = 0  # the episode closing the last bucket
    recent: float | None = None  # mean return of the last 100 episodes
    evals: deque = field(default_factory=lambda: deque(maxlen=MAX_EVALS))  # (index, episode, mean)
    solved_at: int | None = None
    done: bool = False
    final_eval: float | None = None
    final_loop: bool = False
    error: str | None = None
    hyperparameters: Mapping[str, Any] = field(default_factory=dict)
    markers: tuple[tuple[int, str], ...] = ()
    view: Mapping[str, Any] | None = None  # obs, trail and AgentView (no Q-table) of a watched seed

    def take(self, update: Mapping[str, Any]) -> None:
        if update["bucket"] != self.bucket:
            self.means = []
        del self.means[update["start"]:]
        self.means.extend(update["means"])
        for name in ("episodes", "steps", "bucket", "last_end", "recent", "solved_at", "done", "final_eval", "final_loop",
                     "error", "hyperparameters", "markers", "view"):
            if name in update:
                setattr(self, name, update[name])
        self.evals.extend(update["evals"])

    def full_buckets(self, size: int) -> list[float]:
        """Mean return per ``size`` episodes (a multiple of this run's bucket), full ones only."""
        ratio = size // self.bucket
        full = self.last_end // size
        means = self.means[:full * ratio]
        if ratio == 1:
            return means
        return [sum(means[i:i + ratio]) / ratio for i in range(0, len(means), ratio)]


@dataclass(frozen=True)
class Curve:
    """A contestant's returns over its seeds: x (episodes), the mean and a band, and its evaluations."""

    episodes: np.ndarray
    mean: np.ndarray
    low: np.ndarray
    high: np.ndarray
    band: str  # what low-high is: "25–75%" or "min–max"
    window: int  # moving-average window, in points
    eval_episodes: tuple[float, ...] = ()
    eval_means: tuple[float, ...] = ()


def moving_average(rows: np.ndarray, window: int) -> np.ndarray:
    """Each row's trailing mean over ``window`` points (fewer at the start)."""
    if window <= 1:
        return rows
    sums = np.cumsum(rows, axis=1)
    out = sums.copy()
    out[:, window:] = sums[:, window:] - sums[:, :-window]
    counts = np.minimum(np.arange(1, rows.shape[1] + 1), window)
    return out / counts


class Race:
    """The runs of ``contestants`` in ``workers`` processes (default: one per core, at most one per run)."""

    def __init__(self, contestants: Sequence[Contestant], *, workers: int | None = None,
                 metrics_dir: str | None = None) -> None:
        self.contestants = list(contestants)
        self.states = [RunState(c, seed) for c, contestant in enumerate(self.contestants) for seed in contestant.seeds]
        self.members = [[i for i, s in enumerate(self.states) if s.contestant == c] for c in range(len(self.contestants))]
        # One session per contestant in this process, never trained: its world, settings and checks.
        self.models: list[Session] = [c.runs[0].session() for c in self.contestants]
        self.watched = [0] * len(self.contestants)  # which seed's world each contestant shows
        self.errors: list[str] = []
        specs = [run for c in self.contestants for run in c.runs]
        if metrics_dir:
            os.makedirs(metrics_dir, exist_ok=True)
        n = max(1, min(workers or default_workers(), len(specs)))
        with processes.real_stderr():
            self._start(processes.spawn_context(), n, specs, metrics_dir)
        self.training = False
        self.closed = False
        self._rate = (time.perf_counter(), 0, 0.0)  # (when, steps then, steps per second)
        self.watch_seeds()

    def _start(self, context: Any, n: int, specs: list[RunSpec], metrics_dir: str | None) -> None:
        from rlplay.core.race.worker import work

        self._results = processes.queue()
        self._pipes, self._processes, self._synced = [], [], {}
        for w in range(n):
            share = [(i, spec, os.path.join(metrics_dir, run_id(_labels(spec, self.contestants[self.states[i].contestant]))
                                            + ".jsonl") if metrics_dir else None)
                     for i, spec in enumerate(specs) if i % n == w]
            parent, child = context.Pipe()
            process = context.Process(target=work, args=(w, share, child, self._results), daemon=True,
                                      name=f"rlplay-race-{w}")
            process.start()
            child.close()
            self._pipes.append(parent)
            self._processes.append(process)

    # --- commands --------------------------------------------------------------------------
    def _send(self, *command: Any) -> None:
        for pipe in self._pipes:
            try:
                pipe.send(command)
            except (BrokenPipeError, OSError):  # a worker gone (closed, killed): nothing to tell it
                pass

    def train(self) -> None:
        self.training = True
        self._send("train")

    def pause(self) -> None:
        self.training = False
        self._send("pause")

    def hand(self, kind: str) -> None:
        """``"step"`` or ``"episode"`` by hand on every run; training pauses first."""
        self.pause()
        self._send(kind)

    def set_hyperparameter(self, contestant: int, name: str, value: Any) -> Any:
        """Validate now (HyperparameterError), then apply to every seed of ``contestant``."""
        model = self.models[contestant]
        value = getattr(with_value(model.agent.config, name, value, running=True), name)
        model.agent.set(name, value)
        self._send("set", tuple(self.members[contestant]), name, value)
        return value

    def watch(self, contestant: int, seed_index: int) -> None:
        self.watched[contestant] = seed_index % len(self.members[contestant])
        self.watch_seeds()

    def watch_seeds(self) -> None:
        self._send("watch", tuple(self.members[c][i] for c, i in enumerate(self.watched)))

    # --- updates ---------------------------------------------------------------------------
    def poll(self, limit: int = MAX_MESSAGES) -> bool:
        """Take in what the workers sent (at most ``limit`` messages); whether anything changed."""
        changed = False
        for _ in range(limit):
            try:
                message = self._results.get_nowait()
            except (queue.Empty, OSError, ValueError):
                break
            self._take(message)
            changed = True
        return changed

    def _take(self, message: tuple) -> None:
        kind, worker, payload = message
        if kind == "update":
            for update in payload:
                self.states[update["run"]].take(update)
        elif kind == "synced":
            self._synced[worker] = payload
        elif kind == "error":
            self.errors.append(payload)

    def settle(self, timeout: float = 30.0) -> None:
        """Wait until every worker has done all it was asked and sent the result (tests, headless)."""
        token = time.perf_counter_ns()
        self._send("sync", token)
        deadline = time.monotonic() + timeout
        while any(self._synced.get(w) != token for w in range(len(self._pipes))):
            if self.errors:
                raise RlplayError(self.errors[0])
            left = deadline - time.monotonic()
            if left <= 0 or not any(p.is_alive() for p in self._processes):
                raise RlplayError("the race's workers did not answer")
            try:
                self._take(self._results.get(timeout=min(left, 0.1)))
            except queue.Empty:
                continue

    def close(self, timeout: float = CLOSE_TIMEOUT) -> None:
        """Stop every worker: asked first, terminated after ``timeout``; none is left running."""
        if self.closed:
            return
        self.closed = True
        self._send("close")
        processes.stop(self._processes, timeout)
        for pipe in self._pipes:
            pipe.close()
        self._results.cancel_join_thread()
        self._results.close()
        for model in self.models:
            model.close()

    # --- what a UI or the report shows -----------------------------------------------------
    @property
    def done(self) -> bool:
        return all(s.done for s in self.states)

    @property
    def steps(self) -> int:
        return sum(s.steps for s in self.states)

    def steps_per_second(self) -> float:
        """All runs together, over the last second or so."""
        when, before, rate = self._rate
        now, steps = time.perf_counter(), self.steps
        if now - when >= 1.0:
            rate = (steps - before) / (now - when) if self.training else 0.0
            self._rate = (now, steps, rate)
        return rate if self.training and not self.done else 0.0

    def runs_of(self, contestant: int) -> list[RunState]:
        return [self.states[i] for i in self.members[contestant]]

    def curve(self, contestant: int) -> Curve | None:
        """The contestant's mean return over seeds per episode bucket, up to where every seed got."""
        runs = self.runs_of(contestant)
        size = max(r.bucket for r in runs)
        series = [r.full_buckets(size) for r in runs]
        k = min(len(s) for s in series)
        if k == 0:
            return None
        rows = moving_average(np.array([s[:k] for s in series], dtype=np.float64), max(1, k // 20))
        if len(runs) >= 5:
            low, high, band = np.percentile(rows, 25, axis=0), np.percentile(rows, 75, axis=0), "25–75%"
        else:
            low, high, band = rows.min(axis=0), rows.max(axis=0), "min–max"
        evals = _common_evals(runs)
        return Curve(np.arange(1, k + 1) * size, rows.mean(axis=0), low, high, band, max(1, k // 20),
                     tuple(e for e, _ in evals), tuple(m for _, m in evals))

    def row(self, contestant: int) -> Row:
        runs = self.runs_of(contestant)
        recent = [r.recent for r in runs if r.recent is not None]
        finals = [r.final_eval for r in runs if r.final_eval is not None]
        evals = _common_evals(runs)
        greedy = sum(finals) / len(finals) if len(finals) == len(runs) else (evals[-1][1] if evals else None)
        solved = sorted(r.solved_at for r in runs if r.solved_at is not None)
        return Row(self.contestants[contestant].name, len(runs),
                   (min(r.episodes for r in runs), max(r.episodes for r in runs)),
                   sum(recent) / len(recent) if recent else None,
                   (min(recent), max(recent)) if recent else None, greedy,
                   len(solved), float(np.median(solved)) if solved else None, sum(r.done for r in runs),
                   tuple(r.error for r in runs if r.error), sum(r.final_loop for r in runs))

    def hyperparameters(self, contestant: int) -> Mapping[str, Any]:
        runs = self.runs_of(contestant)
        return runs[0].hyperparameters or self.models[contestant].hyperparameters()

    def markers(self, contestant: int) -> tuple[tuple[int, str], ...]:
        return self.runs_of(contestant)[0].markers

    def view(self, contestant: int) -> tuple[int, Mapping[str, Any] | None]:
        """(seed, world view) of the seed the contestant shows; before its worker's first word, the
        contestant's untrained model at its start (as that first word will show it), not an empty world."""
        run = self.states[self.members[contestant][self.watched[contestant]]]
        if run.view is None and run.steps == 0:
            from rlplay.core.race.worker import world_view

            return run.seed, world_view(self.models[contestant])
        return run.seed, run.view

    def alive(self) -> list[int]:
        """Process ids of the workers still running."""
        return [p.pid for p in self._processes if p.is_alive() and p.pid is not None]


def _common_evals(runs: list[RunState]) -> list[tuple[float, float]]:
    """(mean episode, mean greedy return) of each evaluation every seed has made (same step counts)."""
    if not runs or not all(r.evals for r in runs):
        return []
    last = min(r.evals[-1][0] for r in runs)
    first = max(r.evals[0][0] for r in runs)
    by_index = [{i: (e, m) for i, e, m in r.evals if first <= i <= last} for r in runs]
    out = []
    for index in range(first, last + 1):
        points = [b[index] for b in by_index if index in b]
        if len(points) == len(runs):
            out.append((sum(e for e, _ in points) / len(points), sum(m for _, m in points) / len(points)))
    return out


def _labels(spec: RunSpec, contestant: Contestant) -> dict[str, Any]:
    labels = dict(spec.labels) or {"algo": contestant.algo, **{n: v for n, _, v in spec.settings}}
    labels["seed"] = spec.seed
    return labels
