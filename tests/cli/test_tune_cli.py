"""`rlplay tune` as a person runs it: a real Optuna study over real runs, its journal, --resume,
best.toml that `rlplay train` runs, the search space from hp() metadata, and bad --param."""

from __future__ import annotations

import json

import optuna
import pytest
from cli_support import assert_one_line_error, rlplay, summary

from rlplay.core import agents
from rlplay.core.params import specs
from rlplay.core.tune.space import default_space, search_space
from rlplay.core.tune.study import JOURNAL

TUNE = ["cliff", "--algo", "q-learning", "--seeds", "2", "--episodes", "40", "--workers", "2", "--quiet", "--json"]


def journal_trials(folder) -> list:
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(folder / JOURNAL)))
    return optuna.load_study(study_name="rlplay", storage=storage).trials


@pytest.mark.slow
def test_a_study_runs_resumes_and_writes_a_best_toml_that_train_runs(tmp_path):
    out = tmp_path / "study"
    first = summary(rlplay("tune", *TUNE, "--trials", "3", "--out", str(out), timeout=300))
    assert first["trials"] == 3 and first["complete"] + first["pruned"] == 3
    trials = journal_trials(out)
    assert trials[0].params == {"alpha": 0.5, "epsilon": 0.1}  # the first trial is the scene's own settings
    for t in trials:  # each trial's score is the IQM of its runs' scores, recorded in its sweep folder
        if t.state == optuna.trial.TrialState.COMPLETE:
            runs = [json.loads(line) for line in (out / "trials" / f"{t.number:04d}" / "runs.jsonl").read_text().splitlines()]
            assert sorted(r["eval_mean_return"] for r in runs) == sorted(t.user_attrs["scores"])
    assert_one_line_error(rlplay("tune", *TUNE, "--trials", "3", "--out", str(out)), "--resume")
    assert_one_line_error(rlplay("tune", *TUNE[:-4], "--episodes", "41", "--workers", "2", "--trials", "4",
                                 "--out", str(out), "--resume"), "--resume", "budget")
    resumed = summary(rlplay("tune", *TUNE, "--trials", "5", "--out", str(out), "--resume", timeout=300))
    assert resumed["trials"] == 5
    assert [t.params for t in journal_trials(out)[:3]] == [t.params for t in trials]  # kept, not rerun
    assert not [t for t in journal_trials(out)[3:] if t.params in [u.params for u in trials]]  # new draws, not the first ones again
    best = out / "best.toml"
    text = best.read_text()
    for name, value in resumed["best_params"].items():
        assert f"{name} = {value!r}" in text
    assert 'algo = "q-learning"' in text and "episodes = 40" in text
    trained = summary(rlplay("train", str(best), "--json", "--quiet"))
    assert trained["algo"] == "q-learning" and trained["episodes"] == 40
    for name, value in resumed["best_params"].items():
        assert trained["hyperparameters"][name] == pytest.approx(value)


@pytest.mark.parametrize("param,words", [
    ("alpha=0:1", ["--param alpha=0:1", "(0, 1]"]),
    ("alpha=0.5:0.1", ["--param alpha=0.5:0.1", "LOW < HIGH"]),
    ("alpha", ["--param alpha", "NAME=VALUE"]),
    ("speed=1:2", ["--param speed=1:2", "no setting 'speed'", "alpha"]),
    ("ties=first,last", ["--param ties=first,last", "random"]),
    ("epsilon=0:0.5:lin", ["--param epsilon=0:0.5:lin"]),
])
def test_a_bad_param_is_one_line_and_exit_2(tmp_path, param, words):
    assert_one_line_error(rlplay("tune", "cliff", "--algo", "q-learning", "--param", param, "--out", str(tmp_path / "o")), *words)
    assert not (tmp_path / "o").exists()


def test_default_spaces_come_from_hp_metadata():
    tabular = {d.name: d for d in default_space(specs(agents.agent_class("q-learning").Config))}
    assert set(tabular) == {"alpha", "epsilon"} and tabular["alpha"].log and not tabular["epsilon"].log
    dqn = {d.name: d for d in default_space(specs(agents.agent_class("dqn").Config))}
    assert set(dqn) == {"lr"} and dqn["lr"].log and dqn["lr"].low > 0
    # An algorithm that marks nothing is searched over its live settings that have a range.
    mc = {d.name for d in search_space(agents.agent_class("value-iteration").Config, [], "value-iteration")}
    assert mc == {"gamma", "epsilon", "epsilon_min", "epsilon_decay"}
    chosen = search_space(agents.agent_class("dqn").Config, ["loss=huber,mse", "batch_size=32:128"], "dqn")
    assert [(d.name, d.choices, d.integer) for d in chosen] == [("loss", ("huber", "mse"), False), ("batch_size", None, True)]


@pytest.mark.slow
def test_ctrl_c_keeps_finished_trials_exits_130_and_resume_carries_on(tmp_path):
    import signal
    import subprocess
    import time

    from cli_support import RLPLAY

    out = tmp_path / "study"
    args = [*RLPLAY, "tune", *TUNE, "--trials", "50", "--out", str(out)]
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    while not (out / "trials" / "0002").exists():  # two trials finished, a third under way
        assert process.poll() is None and time.monotonic() < deadline, process.communicate()
        time.sleep(0.2)
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr and "--resume" in stderr
    kept = [t for t in journal_trials(out) if t.state.is_finished() and t.state != optuna.trial.TrialState.FAIL]
    assert len(kept) >= 2
    resumed = summary(rlplay("tune", *TUNE, "--trials", str(len(kept) + 1), "--out", str(out), "--resume", timeout=300))
    assert resumed["complete"] + resumed["pruned"] == len(kept) + 1
