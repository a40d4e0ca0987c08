"""Running a sweep: the loop that feeds a backend, and the backends by name.

A backend runs specs and hands back outcomes (:mod:`rlplay.core.sweep.jobs`); it has ``slots``
(runs at once), ``submit(spec)``, ``finished(timeout)`` -> [(spec, outcome or None if
cancelled)], ``cancel()`` (stop every run in flight) and ``close(abort)``. :func:`run_sweep`
keeps at most ``slots`` runs in flight, so that stopping cancels only what is really running
and nothing waits in a queue.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Protocol

from rlplay.core.run.training import RunSpec
from rlplay.core.sweep.grid import run_id
from rlplay.core.sweep.jobs import Outcome
from rlplay.core.sweep.store import SweepDir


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
