"""Sweeps in the core: the grid, run ids, the --out folder, the local process pool and its workers."""

from __future__ import annotations

import os
import time

import pytest
from proc_support import alive, workers

from rlplay.core.errors import RlplayError
from rlplay.core.sweep.grid import SweepSpec, parse_seeds, run_id
from rlplay.core.sweep.local import LocalBackend
from rlplay.core.sweep.jobs import failed
from rlplay.core.sweep.runner import run_sweep
from rlplay.core.sweep.store import SweepDir


# --- the grid ------------------------------------------------------------------------------
def test_grid_is_algos_times_every_setting_list_times_seeds_in_order():
    spec = SweepSpec.from_scene("cliff", algos=("sarsa", "q-learning"), seeds=(0, 1, 2),
                                sets=(("epsilon", "--epsilon", ("0.1", "0.2")), ("alpha", "--set alpha", ("0.5",))),
                                budget={"episodes": 20, "steps": None})
    runs = spec.check()
    assert len(runs) == 2 * 2 * 1 * 3
    assert [r.labels for r in runs[:4]] == [
        {"algo": "sarsa", "epsilon": "0.1", "alpha": "0.5", "seed": 0},
        {"algo": "sarsa", "epsilon": "0.1", "alpha": "0.5", "seed": 1},
        {"algo": "sarsa", "epsilon": "0.1", "alpha": "0.5", "seed": 2},
        {"algo": "sarsa", "epsilon": "0.2", "alpha": "0.5", "seed": 0},
    ]
    assert runs[-1].labels == {"algo": "q-learning", "epsilon": "0.2", "alpha": "0.5", "seed": 2}
    first = runs[0]
    assert (first.algo, first.seed, first.episodes, first.steps) == ("sarsa", 0, 20, None)
    assert first.settings == (("epsilon", "--epsilon", "0.1"), ("alpha", "--set alpha", "0.5"))
    ids = [run_id(r.labels) for r in runs]
    assert ids[0] == "sarsa__epsilon=0.1__alpha=0.5__seed=0" and len(set(ids)) == len(ids)


def test_identity_is_what_sweep_json_has_always_held_so_old_folders_resume():
    import hashlib
    import pickle

    from rlplay.core.world.scenes import load_scene

    scene = load_scene("cliff")
    spec = SweepSpec.from_scene(scene, algos=("sarsa", "q-learning"), seeds=(0, 1),
                                sets=(("alpha", "--set alpha", ("0.1", "0.5")),), budget={"episodes": 20, "steps": None})
    assert spec.identity() == {
        "scene": "cliff", "scene_sha256": hashlib.sha256(scene.text.encode("utf-8")).hexdigest(),
        "algos": ["sarsa", "q-learning"], "sets": {"alpha": ["0.1", "0.5"]}, "seeds": [0, 1], "budget": {"episodes": 20},
    }
    runs = spec.check()
    assert pickle.loads(pickle.dumps(runs)) == runs  # what the process pool and Ray send
    assert runs[0].scene() == spec.scene() == scene


def test_a_grid_point_is_the_run_train_builds_from_the_same_flags():
    from rlplay.cli import build_parser
    from rlplay.cli.flags import run_spec

    spec = SweepSpec.from_scene("cliff", algos=("q-learning",), seeds=(4,), sets=(("epsilon", "--epsilon", ("0.3",)),),
                                budget={"episodes": 50, "eval_episodes": 3})
    (ours,) = spec.check()
    args = build_parser().parse_args(["train", "cliff", "--algo", "q-learning", "--seed", "4", "--epsilon", "0.3",
                                      "--episodes", "50", "--eval-episodes", "3"])
    assert ours.with_(labels={}) == run_spec("cliff", args)


def test_without_algo_the_grid_uses_the_scenes_preset():
    (only,) = SweepSpec.from_scene("gridworld", seeds=(0,)).check()
    assert only.algo == "q-learning" and only.labels == {"algo": "q-learning", "seed": 0}


def test_run_ids_are_file_names_and_keep_odd_values_apart():
    a = run_id({"algo": "dqn", "net": "a/b", "seed": 1})
    b = run_id({"algo": "dqn", "net": "a_b", "seed": 1})
    assert "/" not in a and a != b and b == "dqn__net=a_b__seed=1"
    assert run_id({"algo": "dqn", "net": "a/b", "seed": 1}) == a  # stable


def test_seeds_take_ranges_and_lists():
    assert parse_seeds("0-3") == (0, 1, 2, 3)
    assert parse_seeds("3,5,8") == (3, 5, 8)
    assert parse_seeds("0-1,10") == (0, 1, 10)


# --- the folder ----------------------------------------------------------------------------
def test_the_folder_writes_each_run_whole_and_drops_a_torn_line(tmp_path):
    store = SweepDir(tmp_path / "o")
    assert store.open({"scene": "cliff", "seeds": [0, 1]}, resume=False) == {}
    line = store.add({"run_id": "x__seed=0", "labels": {"algo": "x", "seed": 0}}, b'{"episode": 1}\n')
    assert line["metrics"] == "metrics/x__seed=0.jsonl"
    assert (tmp_path / "o" / line["metrics"]).read_bytes() == b'{"episode": 1}\n'
    store.add({"run_id": "x__seed=1", "labels": {"algo": "x", "seed": 1}, "error": "boom"}, None)
    with open(tmp_path / "o" / "runs.jsonl", "ab") as f:
        f.write(b'{"run_id": "x__se')  # a crash in the middle of a write
    assert sorted(store.records()) == ["x__seed=0", "x__seed=1"]
    assert (tmp_path / "o" / "runs.jsonl").read_bytes().endswith(b'"error": "boom"}\n')
    assert not [p for p in (tmp_path / "o").rglob("*.tmp")]
    with pytest.raises(RlplayError, match="already holds a sweep; add --resume"):
        store.open({"scene": "cliff", "seeds": [0, 1]}, resume=False)
    with pytest.raises(RlplayError, match="seeds 0-1 there, 0-2 here"):
        store.open({"scene": "cliff", "seeds": [0, 1, 2]}, resume=True)
    assert sorted(store.open({"scene": "cliff", "seeds": [0, 1]}, resume=True)) == ["x__seed=0", "x__seed=1"]


# --- the runner ----------------------------------------------------------------------------
class _StoppedWhileWaiting:
    """A backend that finishes what it was given with ``outcome``, and is Ctrl-C'd meanwhile."""

    name, slots = "fake", 2

    def __init__(self, outcome):
        self.outcome, self.given, self.stopped, self.cancelled = outcome, [], False, False

    def submit(self, spec):
        self.given.append(spec)

    def finished(self, timeout):
        self.stopped = True
        done, self.given = self.given, []
        return [(spec, self.outcome(spec)) for spec in done]

    def cancel(self):
        self.cancelled = True


@pytest.mark.parametrize("what", ["ok", "error"])
def test_a_stop_keeps_runs_that_finished_and_drops_errors_it_may_have_caused(tmp_path, what):
    runs = SweepSpec.from_scene("cliff", algos=("q-learning",), seeds=(0, 1, 2, 3), budget={"episodes": 5}).check()
    ok = {"record": {"run_id": "?", "labels": {}, "episodes": 5}, "metrics": b"{}\n"}
    backend = _StoppedWhileWaiting(lambda spec: {**ok, "record": {**ok["record"], "run_id": run_id(spec.labels)}}
                                    if what == "ok" else failed(spec, "the worker was killed"))
    store = SweepDir(tmp_path / "o")
    store.open({}, resume=False)
    result = run_sweep(runs, backend, store, stop=lambda: backend.stopped)
    assert result.stopped and result.not_started == 2 and not backend.cancelled  # nothing was left in flight
    if what == "ok":
        assert len(result.recorded) == 2 and sorted(store.records()) == ["q-learning__seed=0", "q-learning__seed=1"]
    else:  # e.g. Ray's raylet got the terminal's Ctrl-C too: those runs run again on --resume
        assert result.recorded == [] and len(result.cancelled) == 2 and store.records() == {}


# --- the local backend -----------------------------------------------------------------------
def test_a_crashing_run_is_recorded_and_the_others_run(tmp_path):
    runs = SweepSpec.from_scene("cliff", algos=("q-learning",), seeds=(0, 1, 2), budget={"episodes": 30}).check()
    # A setting that only a worker finds wrong: validation was passed by, as for a bug found late.
    runs[1] = runs[1].with_(settings=(("epsilon", "--epsilon", "5"),))
    store = SweepDir(tmp_path / "o")
    store.open({"test": 1}, resume=False)
    backend = LocalBackend(2)
    try:
        result = run_sweep(runs, backend, store)
    finally:
        backend.close()
    assert result.failed == 1 and len(result.recorded) == 3 and not result.cancelled
    records = store.records()
    assert "--epsilon" in records["q-learning__seed=1"]["error"]
    assert records["q-learning__seed=2"]["episodes"] == 30 and "metrics" not in records["q-learning__seed=1"]


def test_abort_kills_the_workers_at_once():
    runs = SweepSpec.from_scene("maze", algos=("q-learning",), seeds=(0, 1), budget={"episodes": 10**8}).check()
    backend = LocalBackend(2)
    try:
        for spec in runs:
            backend.submit(spec)
        deadline = time.monotonic() + 60
        while len(workers(os.getpid())) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        started = workers(os.getpid())
        assert len(started) == 2
    finally:
        backend.close(abort=True)
    assert alive(started) == []
