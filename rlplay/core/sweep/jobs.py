"""A sweep's job: what a worker does with one run, and the outcome it sends back.

:func:`run_one` is the whole of a worker's job: ``run_training`` on the spec it was sent (the
scene's text travels in the spec), the metrics file written in memory and returned as bytes
with the summary. The driver alone writes into
``--out`` (:class:`~rlplay.core.sweep.store.SweepDir`), so on a cluster the workers need no
shared disk, and both backends share one code path for results.
"""

from __future__ import annotations

import io
from typing import Any, Callable

from rlplay.core.errors import RlplayError
from rlplay.core.run.training import RunSpec, run_training
from rlplay.core.sweep.grid import run_id

Outcome = dict[str, Any]  # {"record": the runs.jsonl line, "metrics": bytes or None}


def run_one(spec: RunSpec, stop: Callable[[], bool] | None = None) -> Outcome:
    """One grid point, exactly as ``rlplay train`` would run it. Never raises: a failure is a record.

    The record is the train JSON summary with ``run_id`` and ``labels`` in front, plus ``error``
    for a run that failed. ``stop``: a run stopped by it comes back with ``"interrupted": true``
    (the sweep discards it; it runs again on --resume).
    """
    # In memory, not a file: truncating a reused file costs ext4 a flush, more than a short run's training.
    buffer = io.StringIO()
    try:
        summary = run_training(spec, metrics=buffer, stop=stop)
    except Exception as exc:  # a bad setting found late, a bug: recorded, and the sweep goes on
        return failed(spec, exc)
    metrics = buffer.getvalue().encode("utf-8")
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
