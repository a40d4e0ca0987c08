"""An Optuna study whose trials are ``rlplay train`` runs: K seeds each, scored by the IQM over seeds.

A trial's runs are the sweep's: :class:`~rlplay.core.run.training.RunSpec`\\ s of the scene with
the trial's settings as flags, run by :func:`~rlplay.core.sweep.runner.run_sweep` on a backend
(the process pool or Ray) into ``DIR/trials/NNNN`` (a sweep folder: ``rlplay plot`` draws it).
The seeds run in waves of the backend's slots; after each wave the trial reports the IQM of the
scores so far and the median pruner may stop it there (with one slot: after every seed). The
study is a journal file (``DIR/study.journal``, Optuna's ``JournalFileBackend``), so a resumed
study carries on where it stopped and two machines may share it. Optuna is the ``tune`` extra.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from rlplay.core.errors import RlplayError
from rlplay.core.run.training import BUDGET_FIELDS, RunSpec
from rlplay.core.sweep.runner import Backend, run_sweep
from rlplay.core.sweep.stats import iqm
from rlplay.core.paths import write_atomic
from rlplay.core.sweep.store import SweepDir
from rlplay.core.tune.space import Dimension

INSTALL_HINT = "pip install 'rlplay[tune]'"
STUDY_NAME = "rlplay"
JOURNAL, IDENTITY, BEST = "study.journal", "tune.json", "best.toml"
SCORE_KEYS = {"final": "eval_mean_return", "online": "mean_return_last_100"}


def import_optuna() -> Any:
    try:
        import optuna
    except ImportError:
        raise RlplayError(f"rlplay tune: Optuna is not installed; {INSTALL_HINT}") from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


@dataclass(frozen=True)
class TuneSpec:
    """A study, as asked: the base run (scene, algo, fixed settings, budget), what to search, how."""

    base: RunSpec
    space: tuple[Dimension, ...]
    seeds: int = 3
    trials: int = 20
    objective: str = "final"
    sampler: str = "tpe"
    pruner: str = "median"
    study_seed: int = 0

    def trial_runs(self, values: dict[str, Any], number: int) -> list[RunSpec]:
        """The trial's runs: seeds 0..K-1, the fixed flags with the trial's values over them."""
        searched = set(values)
        settings = tuple(s for s in self.base.settings if s[0] not in searched) + tuple(
            (name, f"--param {name}", value) for name, value in values.items())
        return [self.base.with_(settings=settings, seed=seed,
                                labels={"algo": self.base.algo or self.base.scene().algo, "trial": number, "seed": seed})
                for seed in range(self.seeds)]

    def identity(self) -> dict[str, Any]:
        """What makes two studies the same study (DIR/tune.json; --resume compares it)."""
        return {"scene": self.base.scene_text.name,
                "scene_sha256": hashlib.sha256(self.base.scene_text.text.encode("utf-8")).hexdigest(),
                "algo": self.base.algo, "settings": {name: value for name, _, value in self.base.settings},
                "space": [d.to_json() for d in self.space], "seeds": self.seeds, "objective": self.objective,
                "sampler": self.sampler, "pruner": self.pruner, "study_seed": self.study_seed,
                "budget": {k: getattr(self.base, k) for k in BUDGET_FIELDS if getattr(self.base, k) is not None}}

    def start_values(self) -> dict[str, Any]:
        """The preset's values (with the fixed flags) of the searched settings, where inside the space:
        the first trial, so the study starts from what the scene does."""
        scene, algo, typed = self.base.check()
        session = self.base.session((scene, algo, typed))  # its settings: the preset's as a session takes them
        try:
            preset = session.hyperparameters()
        finally:
            session.close()
        out = {}
        for d in self.space:
            value = preset.get(d.name)
            inside = value in d.choices if d.choices is not None else (
                value is not None and d.low <= value <= d.high)
            if inside:
                out[d.name] = value
        return out


@dataclass
class TrialOutcome:
    number: int
    state: str  # "complete", "pruned", "failed", "stopped"
    values: dict[str, Any]
    scores: list[float] = field(default_factory=list)
    value: float | None = None
    error: str | None = None


def open_study(spec: TuneSpec, folder: Path, *, resume: bool) -> Any:
    """The study in ``folder``: new, or (``resume``) the one there if it is this study."""
    optuna = import_optuna()
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    marker = folder / IDENTITY
    identity = json.loads(json.dumps(spec.identity()))
    if marker.is_file():
        if not resume:
            raise RlplayError(f"--out {folder}: already holds a study; add --resume to carry it on, or choose another --out")
        theirs = json.loads(marker.read_text(encoding="utf-8"))
        if theirs != identity:
            changed = sorted(k for k in identity if theirs.get(k) != identity[k])
            raise RlplayError(f"--resume: {folder} holds a different study ({', '.join(changed)} differ); "
                              "use the same scene and flags, or another --out")
    elif folder.is_dir() and any(folder.iterdir()):
        raise RlplayError(f"--out {folder}: the folder is not empty and holds no study; choose a new or empty folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RlplayError(f"--out {folder}: cannot create the folder ({exc.strerror})") from None
    write_atomic(marker, json.dumps(identity, indent=2) + "\n")
    pruner = optuna.pruners.MedianPruner(n_startup_trials=3) if spec.pruner == "median" else optuna.pruners.NopPruner()
    storage = JournalStorage(JournalFileBackend(str(folder / JOURNAL)))
    study = optuna.create_study(study_name=STUDY_NAME, storage=storage, pruner=pruner, direction="maximize",
                                load_if_exists=True)
    # Seeded, and on a resumed study seeded past the trials it has: a sampler that starts again from
    # the same seed would draw the first session's settings again.
    seed = spec.study_seed + len(study.trials)
    study.sampler = (optuna.samplers.TPESampler(seed=seed) if spec.sampler == "tpe"
                     else optuna.samplers.RandomSampler(seed=seed))
    for trial in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        study.tell(trial.number, state=optuna.trial.TrialState.FAIL)  # left by a stopped session
    if not study.trials:
        start = spec.start_values()
        if start:
            study.enqueue_trial(start)
    return study


def finished_trials(study: Any) -> int:
    from optuna.trial import TrialState

    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)))


def run_study(spec: TuneSpec, study: Any, folder: Path, backend: Backend, *, stop: Callable[[], bool] = lambda: False,
              on_trial: Callable[[TrialOutcome], None] | None = None) -> bool:
    """Trials until the study has ``spec.trials`` finished (complete or pruned) ones; False if stopped."""
    from optuna.trial import TrialState

    score_key = SCORE_KEYS[spec.objective]
    while finished_trials(study) < spec.trials:
        if stop():
            return False
        trial = study.ask()
        values = {d.name: d.suggest(trial) for d in spec.space}
        outcome = TrialOutcome(trial.number, "complete", values)
        runs = spec.trial_runs(values, trial.number)
        store = SweepDir(folder / "trials" / f"{trial.number:04d}")
        store.create({"trial": trial.number, "values": values, **spec.identity()})
        for start in range(0, len(runs), backend.slots):
            result = run_sweep(runs[start:start + backend.slots], backend, store, stop=stop)
            if result.stopped:
                outcome.state = "stopped"
                break
            errors = [r["error"] for r in result.recorded if "error" in r]
            if errors:
                outcome.state, outcome.error = "failed", errors[0]
                break
            outcome.scores += [r[score_key] for r in result.recorded if r.get(score_key) is not None]
            if len(outcome.scores) < len(runs):
                trial.report(iqm(outcome.scores), step=len(outcome.scores))
                if trial.should_prune():
                    outcome.state = "pruned"
                    break
        outcome.value = iqm(outcome.scores)
        trial.set_user_attr("scores", outcome.scores)
        if outcome.state == "complete" and outcome.value is not None:
            study.tell(trial, outcome.value)
        elif outcome.state == "pruned":
            study.tell(trial, state=TrialState.PRUNED)
        else:
            if outcome.error:
                trial.set_user_attr("error", outcome.error)
            study.tell(trial, state=TrialState.FAIL)
        if on_trial is not None:
            on_trial(outcome)
        if outcome.state == "stopped":
            return False
    return True


def best_scene_text(spec: TuneSpec, best: dict[str, Any]) -> str:
    """The scene with the best settings (and the study's budget): what ``rlplay train DIR/best.toml`` runs."""
    import tomlkit

    base = spec.base.with_(settings=tuple(s for s in spec.base.settings if s[0] not in best)
                           + tuple((k, f"--param {k}", v) for k, v in best.items()))
    scene, algo, typed = base.check()
    from rlplay.core import agents
    from rlplay.core.params import specs

    doc = tomlkit.parse(spec.base.scene_text.text)
    if algo != scene.algo:  # another algorithm keeps the settings it shares with the preset, as a session does
        shared = specs(agents.agent_class(algo).Config)
        kept = tomlkit.table()
        for key, value in doc.get("agent", {}).items():
            if key in shared:
                kept[key] = value
        doc["agent"] = kept
    agent = doc.setdefault("agent", tomlkit.table())
    agent["algo"] = algo
    for name, value in typed.items():
        agent[name] = value
    train = doc.setdefault("train", tomlkit.table())
    if base.episodes is not None or base.steps is not None:
        for key in ("episodes", "steps"):
            if getattr(base, key) is None:
                train.pop(key, None)
    for key in BUDGET_FIELDS:
        if getattr(base, key) is not None:
            train[key] = getattr(base, key)
    doc["title"] = f"{scene.title} (tuned)" if getattr(scene, "title", None) else "tuned"
    return tomlkit.dumps(doc)


def write_best(spec: TuneSpec, study: Any, folder: Path) -> Path | None:
    from optuna.trial import TrialState

    if not study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        return None
    path = folder / BEST
    write_atomic(path, best_scene_text(spec, dict(study.best_trial.params)))
    return path
