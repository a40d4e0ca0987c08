"""``rlplay tune``: an Optuna study with a live table, then the best settings, importances and best.toml.

Ctrl-C once: the trial in flight is stopped (and not counted), every finished trial stays in the
journal, exit 130; ``--resume`` carries on. Ctrl-C again: the workers are killed at once.
"""

from __future__ import annotations

import json
import sys
import threading
from pathlib import Path
from typing import Any

from rlplay.core.errors import RlplayError


def run(args: Any) -> int:
    from rlplay.cli.stopping import run_stoppable

    return run_stoppable(_tune, args, "finished trials")


def tune_spec(args: Any):
    """The study the flags ask for, every value checked before anything runs."""
    from rlplay.cli.flags import budget, settings
    from rlplay.core import agents
    from rlplay.core.run.training import RunSpec
    from rlplay.core.tune.space import search_space
    from rlplay.core.tune.study import TuneSpec

    for flag, value, low in (("--trials", args.trials, 1), ("--seeds", args.seeds, 1)):
        if value < low:
            raise RlplayError(f"{flag}: expected a whole number >= {low}, got {value}")
    base = RunSpec.from_scene(args.scene, algo=args.algo, settings=settings(args), **budget(args))
    _, algo, _ = base.check()
    space = search_space(agents.agent_class(algo).Config, args.param, algo)
    spec = TuneSpec(base.with_(algo=algo), tuple(space), seeds=args.seeds, trials=args.trials,
                    objective=args.objective, sampler=args.sampler, pruner=args.pruner, study_seed=args.study_seed)
    for values in (_edge(space, 0), _edge(space, -1)):  # a range's ends must be settings the algorithm takes
        spec.trial_runs(values, 0)[0].check()
    return spec


def _edge(space: list, end: int) -> dict[str, Any]:
    return {d.name: (d.choices[end] if d.choices is not None else (d.low, d.high)[end]) for d in space}


def _tune(args: Any, stop: threading.Event) -> int:
    from rlplay.core.sweep.local import default_workers
    from rlplay.core.sweep.runner import open_backend
    from rlplay.core.tune.study import open_study, run_study, write_best

    spec = tune_spec(args)
    from rlplay.cli.flags import check_backend

    workers = min(default_workers() if args.workers is None else args.workers, spec.seeds)
    check_backend(args, workers)
    folder = Path(args.out)
    study = open_study(spec, folder, resume=args.resume)
    live = _Live(spec, study, quiet=args.quiet or args.json)
    backend = None
    try:
        with live:
            backend = open_backend(args.backend, workers, args.ray_address)
            done = run_study(spec, study, folder, backend, stop=stop.is_set, on_trial=live.trial)
        backend.close()
    except BaseException:
        if backend is not None:
            backend.close(abort=True)
        raise
    best = write_best(spec, study, folder)
    from rlplay.cli.tune_report import report, summary

    if args.json:
        print(json.dumps(summary(spec, study, best)))
    else:
        report(spec, study, best)
    if not done:
        print(f"stopped by Ctrl-C: finished trials are kept in {folder}; carry on with --resume", file=sys.stderr)
        return 130
    return 0


class _Live:
    """A progress bar over trials and a table of the best ones so far, on stderr."""

    def __init__(self, spec: Any, study: Any, quiet: bool) -> None:
        from rlplay.core.tune.study import finished_trials

        self.spec, self.study, self.quiet = spec, study, quiet
        self.live = self.progress = None
        if quiet:
            return
        from rich.console import Console, Group
        from rich.live import Live
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self._group = Group
        self.progress = Progress(TextColumn("[bold]trials"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
        self.task = self.progress.add_task("trials", total=spec.trials, completed=min(finished_trials(study), spec.trials))
        self.live = Live(self._view(), console=Console(stderr=True), refresh_per_second=4)

    def _view(self) -> Any:
        from rlplay.cli.tune_report import best_table

        return self._group(self.progress, best_table(self.spec, self.study, 5))

    def __enter__(self) -> "_Live":
        if self.live is not None:
            self.live.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.live is not None:
            self.live.__exit__(*exc)

    def trial(self, outcome: Any) -> None:
        if self.live is None:
            return
        if outcome.state in ("complete", "pruned"):
            self.progress.advance(self.task)
        self.live.update(self._view())
