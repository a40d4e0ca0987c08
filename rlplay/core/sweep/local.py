"""The local backend: a pool of worker processes on this machine, one run per process at a time.

Workers are *spawned* (a fresh interpreter each), never forked: a fork of a process that has
loaded torch can deadlock on its thread pools. Each worker ignores SIGINT, since a terminal's
Ctrl-C reaches the whole process group and the parent decides what stopping means; the parent
stops runs in flight through a shared event that ``run_training`` polls (at least every 64
steps), so a stopped worker returns at once and exits with the pool. One torch thread per
worker needs nothing here: deep agents set torch's threads from their ``threads`` setting,
which defaults to 1, when they are built.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from rlplay.core.run.training import RunSpec
from rlplay.core.sweep.jobs import Outcome, failed, run_one

_stop_event: Any = None  # in a worker: the parent's "stop now" event


def _init_worker(stop_event: Any) -> None:
    global _stop_event
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _stop_event = stop_event


def _run_in_worker(spec: RunSpec) -> Outcome:
    return run_one(spec, stop=_stop_event.is_set)


def default_workers() -> int:
    """The cores this process may use (a sweep's or a race's default number of workers)."""
    try:
        return len(os.sched_getaffinity(0))  # the cores this process may use, not all the machine has
    except AttributeError:
        return os.cpu_count() or 1


class LocalBackend:
    name = "local"

    def __init__(self, workers: int) -> None:
        self.slots = workers
        self._context = multiprocessing.get_context("spawn")
        self._stop = self._context.Event()
        self._pool = self._new_pool()
        self._in_flight: dict[Future, RunSpec] = {}

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=self.slots, mp_context=self._context,
                                   initializer=_init_worker, initargs=(self._stop,))

    def submit(self, spec: RunSpec) -> None:
        self._in_flight[self._pool.submit(_run_in_worker, spec)] = spec

    def finished(self, timeout: float) -> list[tuple[RunSpec, Outcome | None]]:
        if not self._in_flight:
            return []
        done, _ = wait(self._in_flight, timeout=timeout, return_when=FIRST_COMPLETED)
        out: list[tuple[RunSpec, Outcome | None]] = []
        broken = False
        for future in done:
            spec = self._in_flight.pop(future)
            try:
                out.append((spec, future.result()))
            except BrokenProcessPool:  # a worker died (killed, out of memory): every run it shared fails
                broken = True
                out.append((spec, None if self._stop.is_set() else failed(spec, "its worker process died (killed? out of memory?)")))
            except Exception as exc:  # e.g. a spec that could not be sent to the worker
                out.append((spec, failed(spec, exc)))
        if broken and not self._stop.is_set():
            self._pool.shutdown(wait=True)
            self._pool = self._new_pool()
        return out

    def cancel(self) -> None:
        self._stop.set()

    def close(self, abort: bool = False) -> None:
        """Wait for the workers to exit; ``abort``: terminate them first (a second Ctrl-C)."""
        if abort:
            self._stop.set()
            terminate = getattr(self._pool, "terminate_workers", None)  # Python 3.14 and later
            if terminate is not None:
                terminate()
            else:
                for process in list((self._pool._processes or {}).values()):
                    if process.is_alive():
                        process.terminate()
        self._pool.shutdown(wait=True, cancel_futures=True)
