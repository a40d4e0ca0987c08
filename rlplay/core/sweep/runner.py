"""Running a sweep: the worker function both backends run, and the loop that feeds a backend.

:func:`run_one` is the whole of a worker's job: ``run_training`` on the spec it was sent (the
scene's text travels in the spec), the metrics file written to a temporary folder on the
worker's own disk and returned as bytes with the summary. The driver alone writes into
``--out`` (:class:`~rlplay.core.sweep.store.SweepDir`), so on a cluster the workers need no
shared disk, and both backends share one code path for results.

A backend runs specs and hands back outcomes; it has ``slots`` (runs at once), ``submit(spec)``,
``finished(timeout)`` -> [(spec, outcome or None if cancelled)], ``cancel()`` (stop every run in
flight) and ``close(abort)``. :func:`run_sweep` keeps at most ``slots`` runs in flight, so that
stopping cancels only what is really running and nothing waits in a queue.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

from rlplay.core.errors import RlplayError
from rlplay.core.run.training import RunSpec, run_training
from rlplay.core.sweep.grid import run_id
from rlplay.core.sweep.store import SweepDir

Outcome = dict[str, Any]  # {"record": the runs.jsonl line, "metrics": bytes or None}


def run_one(spec: RunSpec, stop: Callable[[], bool] | None = None) -> Outcome:
    """One grid point, exactly as ``rlplay train`` would run it. Never raises: a failure is a record.

    The record is the train JSON summary with ``run_id`` and ``labels`` in front, plus ``error``
    for a run that failed. ``stop``: a run stopped by it comes back with ``"interrupted": true``
    (the sweep discards it; it runs again on --resume).
    """
    with tempfile.TemporaryDirectory(prefix="rlplay-run-") as folder:
        path = os.path.join(folder, "metrics.jsonl")
        try:
            summary = run_training(spec, metrics=path, stop=stop)
        except Exception as exc:  # a bad setting found late, a bug: recorded, and the sweep goes on
            return failed(spec, exc)
        with open(path, "rb") as f:
            metrics = f.read()
    return {"record": {"run_id": run_id(spec.labels), "labels": dict(spec.labels), **summary}, "metrics": metrics}


def failed(spec: RunSpec, error: BaseException | str) -> Outcome:
    """The record of a run that produced no summary."""
    if isinstance(error, BaseException):
        text = " ".join(str(error).split())  # one line, as the CLI prints errors
        # Input errors read as they do from `rlplay train`; anything else says what it was.
        error = text if isinstance(error, RlplayError) and text else f"{type(error).__name__}: {text}".rstrip(": ")
    record = {"run_id": run_id(spec.labels), "labels": dict(spec.labels), "scene": spec.scene_text.name,
              "algo": spec.algo, "seed": spec.seed, "error": error}
    return {"record": record, "metrics": None}


class Backend(Protocol):
    name: str
    slots: int

    def submit(self, spec: RunSpec) -> None: ...
    def finished(self, timeout: float) -> list[tuple[RunSpec, Outcome | None]]: ...
    def cancel(self) -> None: ...
    def close(self, abort: bool = False) -> None: ...


def open_backend(name: str, workers: int, address: str | None = None) -> Backend:
    """The backend by name; Ray is imported only here, only for ``ray``."""
    if name == "ray":
        from rlplay.core.sweep.ray_backend import RayBackend

        return RayBackend(workers, address)
    from rlplay.core.sweep.local import LocalBackend

    return LocalBackend(workers)


@dataclass
class SweepResult:
    recorded: list[dict] = field(default_factory=list)  # runs finished (or failed) in this session
    cancelled: list[str] = field(default_factory=list)  # run ids stopped in flight, not recorded
    not_started: int = 0
    stopped: bool = False  # stop() said so before the grid was done

    @property
    def failed(self) -> int:
        return sum("error" in r for r in self.recorded)


def run_sweep(runs: list[RunSpec], backend: Backend, store: SweepDir, *, stop: Callable[[], bool] = lambda: False,
              on_record: Callable[[dict], None] | None = None, poll: float = 0.1) -> SweepResult:
    """Run ``runs`` on ``backend``, recording each in ``store`` as it finishes.

    ``stop`` is polled every ``poll`` seconds: once true, nothing more is dispatched, the runs in
    flight are cancelled (a run that finished meanwhile is still kept, one that failed is not)
    and this returns when they have stopped. The caller owns the backend and closes it.
    """
    result = SweepResult()
    todo = list(reversed(runs))  # pop() from the end keeps grid order
    in_flight: dict[str, RunSpec] = {}
    while todo or in_flight:
        if not result.stopped and stop():
            result.stopped = True
            result.not_started = len(todo)
            todo.clear()
            if in_flight:
                backend.cancel()
        while todo and len(in_flight) < backend.slots:
            spec = todo.pop()
            in_flight[run_id(spec.labels)] = spec
            backend.submit(spec)
        for spec, outcome in backend.finished(poll):
            rid = run_id(spec.labels)
            in_flight.pop(rid, None)
            # Once stopping, an error is most likely the stop itself (a terminal's Ctrl-C reaches
            # Ray's raylet too): not recorded, so the run runs again on --resume.
            if outcome is None or outcome["record"].get("interrupted") or ("error" in outcome["record"] and stop()):
                result.cancelled.append(rid)
                continue
            record = store.add(outcome["record"], outcome["metrics"])
            result.recorded.append(record)
            if on_record is not None:
                on_record(record)
    return result
