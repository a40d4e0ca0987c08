"""The Ray backend on a real local Ray (2 CPUs): the same runs, byte for byte, as the local backend.

Ray is in the test extra, so this runs in CI; it is imported plainly, not skipped when missing.
"""

from __future__ import annotations

import json
import logging
import time

import pytest
import ray
from cli_support import assert_one_line_error, rlplay

from rlplay.core.sweep.grid import SweepSpec, run_id
from rlplay.core.sweep.local import LocalBackend
from rlplay.core.sweep.ray_backend import RayBackend
from rlplay.core.sweep.runner import run_sweep
from rlplay.core.sweep.store import SweepDir

TIMINGS = {"wall_seconds", "steps_per_second", "eval_seconds"}


def test_the_cli_runs_a_sweep_on_a_ray_of_its_own(tmp_path):
    # First in this file: the module's shared Ray below is not up yet, so two never run at once.
    done = rlplay("sweep", "cliff", "--algo", "q-learning", "--seeds", "0-1", "--episodes", "100", "--backend", "ray",
                  "--workers", "2", "--json", "--quiet", "--out", str(tmp_path / "o"), timeout=180)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout.splitlines()[-1])
    assert (data["finished"], data["failed"]) == (2, 0)
    assert "Traceback" not in done.stderr


def test_an_address_nobody_answers_at_exits_2_at_once(tmp_path):
    done = rlplay("sweep", "cliff", "--backend", "ray", "--ray-address", "127.0.0.1:1", "--quiet",
                  "--out", str(tmp_path / "o"))
    assert_one_line_error(done, "--ray-address 127.0.0.1:1", "nothing answers")
    assert not (tmp_path / "o").exists()


@pytest.fixture(scope="module")
def local_ray():
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level=logging.ERROR)
    yield
    ray.shutdown()


def _sweep(backend, runs, folder, identity, **kwargs):
    store = SweepDir(folder)
    store.open(identity, resume=False)
    try:
        result = run_sweep(runs, backend, store, **kwargs)
    finally:
        backend.close()
    return store, result


def test_ray_runs_equal_local_runs_byte_for_byte(tmp_path, local_ray):
    spec = SweepSpec.from_scene("cliff", algos=("sarsa", "q-learning"), seeds=(0, 1),
                                budget={"episodes": 200, "eval_every": 1000, "eval_episodes": 3})
    runs = spec.check()
    local, _ = _sweep(LocalBackend(2), runs, tmp_path / "local", spec.identity())
    on_ray, result = _sweep(RayBackend(2), runs, tmp_path / "ray", spec.identity())
    assert ray.is_initialized()  # the backend used the Ray it found and left it up
    assert len(result.recorded) == 4 and result.failed == 0
    ours, theirs = local.records(), on_ray.records()
    assert set(ours) == set(theirs) == {run_id(r.labels) for r in runs}
    for rid in ours:
        assert local.metrics_text(ours[rid]) == on_ray.metrics_text(theirs[rid])
        assert (tmp_path / "local" / ours[rid]["metrics"]).read_bytes() == \
               (tmp_path / "ray" / theirs[rid]["metrics"]).read_bytes()
        assert {k: v for k, v in ours[rid].items() if k not in TIMINGS} == \
               {k: v for k, v in theirs[rid].items() if k not in TIMINGS}


def test_stopping_cancels_the_ray_tasks_in_flight(tmp_path, local_ray):
    spec = SweepSpec.from_scene("maze", algos=("q-learning",), seeds=(0, 1, 2), budget={"episodes": 10**8})
    runs = spec.check()
    t0 = time.monotonic()
    store, result = _sweep(RayBackend(2), runs, tmp_path / "o", spec.identity(), stop=lambda: time.monotonic() > t0 + 2)
    assert result.stopped and sorted(result.cancelled) == sorted(run_id(r.labels) for r in runs[:2])
    assert result.not_started == 1 and result.recorded == [] and store.records() == {}
    assert time.monotonic() - t0 < 60
