"""TensorBoard logs: a run's metrics lines as TensorBoard scalars, one TensorBoard run per rlplay run.

The source is the same JSON line ``--metrics`` writes (an episode, or an evaluation with an
``"eval"`` key), so ``train`` logs live as it trains and a sweep or a race logs each run from the
metrics it brings back: the same scalars either way. Written with TensorBoard's own
``SummaryWriter`` (``torch.utils.tensorboard``); TensorBoard is the optional ``tensorboard`` extra.
"""

from __future__ import annotations

import os
import re
from typing import Any, Mapping

from rlplay.core.errors import RlplayError

INSTALL_HINT = "pip install 'rlplay[tensorboard]'"
_UNSAFE = re.compile(r"[^A-Za-z0-9._=+,-]")

# metrics key -> TensorBoard tag; episodes are logged against env steps (the x every curve shares)
EPISODE_TAGS = {"return": "episode/return", "length": "episode/length", "epsilon": "episode/epsilon",
                "loss": "episode/loss"}
EVAL_TAGS = {"mean_return": "eval/mean_return", "min_return": "eval/min_return", "max_return": "eval/max_return"}


def run_name(labels: Mapping[str, Any]) -> str:
    """A TensorBoard run's folder name from a run's labels: ``q-learning,alpha=0.5,seed=3``."""
    parts = [str(labels["algo"])] if "algo" in labels else []
    parts += [f"{k}={v}" for k, v in labels.items() if k != "algo"]
    return _UNSAFE.sub("_", ",".join(parts)) or "run"


class TensorBoardRun:
    """One TensorBoard run under ``folder``/``name``; :meth:`row` takes a metrics line."""

    def __init__(self, folder: str, name: str) -> None:
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ImportError:  # torch is there; its writer needs the tensorboard package
            raise RlplayError(f"--tensorboard {folder}: TensorBoard is not installed; {INSTALL_HINT}") from None
        try:
            os.makedirs(folder, exist_ok=True)
        except OSError as exc:
            raise RlplayError(f"--tensorboard {folder}: cannot write ({exc.strerror})") from None
        self.writer = SummaryWriter(log_dir=os.path.join(folder, name))

    def row(self, row: Mapping[str, Any]) -> None:
        tags = EVAL_TAGS if "eval" in row else EPISODE_TAGS
        for key, tag in tags.items():
            value = row.get(key)
            if value is not None:
                self.writer.add_scalar(tag, float(value), global_step=int(row["steps"]))

    def rows(self, metrics_text: str) -> None:
        import json

        for line in metrics_text.splitlines():
            if line.strip():
                self.row(json.loads(line))

    def close(self) -> None:
        self.writer.close()


def log_metrics(folder: str, labels: Mapping[str, Any], metrics_text: str | bytes) -> None:
    """A finished run's metrics (a sweep's, a race's) as one TensorBoard run named by its labels."""
    run = TensorBoardRun(folder, run_name(labels))
    try:
        run.rows(metrics_text.decode("utf-8") if isinstance(metrics_text, bytes) else metrics_text)
    finally:
        run.close()


def check_available(folder: str) -> None:
    """Fail before training, not after, when the writer cannot be had."""
    try:
        import tensorboard  # noqa: F401
    except ImportError:
        raise RlplayError(f"--tensorboard {folder}: TensorBoard is not installed; {INSTALL_HINT}") from None
