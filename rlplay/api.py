"""rlplay's public Python API, for notebooks and scripts.

Stable (kept working across versions): the names in ``__all__`` and their documented arguments;
the JSON fields of a summary and of a metrics row, as the README lists them. Everything under
``rlplay.core``, ``rlplay.cli`` and ``rlplay.tui`` is internal and may change. The API runs what
the CLI runs: :class:`~rlplay.core.run.training.RunSpec` and ``run_training`` for a run (the same
seed gives the same metrics as ``rlplay train``), the sweep's runner and statistics for a sweep.

>>> from rlplay import api
>>> run = api.Run("cliff", algo="q-learning", seed=0)
>>> summary = run.train(episodes=50)
>>> summary["episodes"], len(run.metrics())
(50, 50)
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

from rlplay.core.run.training import RunSpec, run_training
from rlplay.core.world.scenes import Scene, load_scene, parse_scene

__all__ = ["Scene", "scene", "scene_from_text", "scenes", "Run", "load", "sweep", "SweepTable"]


def scenes() -> list[str]:
    """The bundled scenes' names."""
    from rlplay.core.world.scenes import bundled_names

    return bundled_names()


def scene(ref: str | os.PathLike) -> Scene:
    """A bundled scene by name (``"cliff"``) or a scene file's path; RlplayError if it is not valid."""
    return load_scene(str(ref))


def scene_from_text(text: str, name: str = "custom") -> Scene:
    """A scene built in code, from its TOML text (the format of a scene file)."""
    return parse_scene(text, source=f"<{name}>", name=name)


class Run:
    """One agent on one scene: train it for a budget, evaluate it, read its metrics, save it.

    ``settings``: hyperparameters by name (as ``--set NAME=VALUE``); ``seed``: None is the scene's.
    Training twice goes on from where the first stopped.
    """

    def __init__(self, scene: str | Scene, algo: str | None = None, settings: Mapping[str, Any] | None = None,
                 seed: int | None = None, *, session: Any = None) -> None:
        ref = scene if isinstance(scene, Scene) else load_scene(str(scene))
        self.spec = RunSpec.from_scene(ref, algo=algo, seed=seed,
                                       settings=tuple((k, f"--set {k}", v) for k, v in (settings or {}).items()))
        self.session = session or self.spec.session()
        self._rows: list[dict[str, Any]] = []

    @property
    def algo(self) -> str:
        return self.session.algo

    @property
    def seed(self) -> int:
        return self.session.seed

    def train(self, episodes: int | None = None, steps: int | None = None, *, eval_every: int | None = None,
              eval_episodes: int | None = None) -> dict[str, Any]:
        """Train (with neither ``episodes`` nor ``steps``: the scene's budget), then evaluate greedily
        on fresh seeds; the summary ``rlplay train --json`` prints."""
        spec = self.spec.with_(episodes=episodes, steps=steps, eval_every=eval_every, eval_episodes=eval_episodes)
        if eval_every is not None:
            self.session.set_eval_plan(spec.plan(self.session.scene))
        return run_training(spec, self.session, on_episode=lambda r: self._rows.append(r.to_json()),
                            on_eval=lambda r: self._rows.append(r.to_json()))

    def evaluate(self, episodes: int = 10) -> list[float]:
        """The greedy policy's returns on ``episodes`` fresh episodes (``rlplay eval``'s seeds)."""
        return self.session.evaluate(episodes)

    def metrics(self, evaluations: bool = False) -> list[dict[str, Any]]:
        """One row per training episode (``--metrics``'s lines); ``evaluations``: the evaluation rows instead."""
        return [dict(r) for r in self._rows if ("eval" in r) == evaluations]

    def metrics_frame(self, evaluations: bool = False) -> Any:
        """:meth:`metrics` as a pandas DataFrame (pandas must be installed)."""
        try:
            import pandas
        except ImportError:
            raise ImportError("metrics_frame needs pandas: pip install pandas") from None
        return pandas.DataFrame(self.metrics(evaluations))

    def save(self, path: str | os.PathLike) -> None:
        """The agent file ``rlplay eval``, ``rlplay play --load`` and :func:`load` read."""
        self.session.save(str(path))

    def hyperparameters(self) -> dict[str, Any]:
        return self.session.hyperparameters()


def load(path: str | os.PathLike) -> Run:
    """A saved agent as a :class:`Run`, its scene and settings as saved."""
    from rlplay.core.run.session import Session

    session = Session.load(str(path))
    run = Run(session.scene, algo=session.algo, seed=session.seed, session=session)
    return run


@dataclass(frozen=True)
class SweepTable:
    """A sweep's result: one row per configuration (the sweep table's columns) and the folder."""

    rows: list[dict[str, Any]]
    out: str

    def frame(self) -> Any:
        import pandas

        return pandas.DataFrame(self.rows)


def sweep(scene: str | Scene, *, algos: Iterable[str] = (), seeds: Iterable[int] = range(10),
          settings: Mapping[str, Iterable[Any]] | None = None, out: str | os.PathLike | None = None,
          workers: int | None = None, **budget: Any) -> SweepTable:
    """Train every algorithm × setting value × seed, as ``rlplay sweep`` does, on local processes;
    ``budget``: ``episodes``, ``steps``, ``eval_every``, ... (``RunSpec``'s budget fields)."""
    from rlplay.core.sweep.grid import SweepSpec
    from rlplay.core.sweep.local import LocalBackend, default_workers
    from rlplay.core.sweep.runner import run_sweep
    from rlplay.core.sweep.stats import summarise
    from rlplay.core.sweep.store import SweepDir

    ref = scene if isinstance(scene, Scene) else load_scene(str(scene))
    sets = tuple((k, f"--set {k}", tuple(str(v) for v in values)) for k, values in (settings or {}).items())
    spec = SweepSpec.from_scene(ref, algos=tuple(algos), sets=sets, seeds=tuple(seeds), budget=budget)
    runs = spec.check()
    folder = str(out) if out is not None else tempfile.mkdtemp(prefix="rlplay-sweep-")
    store = SweepDir(folder)
    store.open(spec.identity(), resume=False)
    backend = LocalBackend(min(workers or default_workers(), len(runs)))
    try:
        run_sweep(runs, backend, store)
    finally:
        backend.close()
    summaries = summarise(runs, store.records(), ref.solved, store.metrics_text)
    rows = [{**s.labels, **{k: v for k, v in s.to_json().items() if k != "labels"}} for s in summaries]
    return SweepTable(rows, str(Path(folder)))
