"""`rlplay sweep` as a person runs it: validation, the report, the --out folder and --resume,
failures, Ctrl-C, and that every run is byte for byte the `rlplay train` run of its grid point."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cli_support import assert_one_line_error, rlplay
from proc_support import alive, children, workers

from rlplay.core.sweep.grid import SweepSpec, run_id
from rlplay.core.sweep.local import LocalBackend
from rlplay.core.sweep.runner import run_sweep
from rlplay.core.sweep.store import SweepDir

RLPLAY = [sys.executable, "-m", "rlplay"]


def sweep(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return rlplay("sweep", *args, timeout=timeout)


def lines(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


# --- input -----------------------------------------------------------------------------------
@pytest.mark.parametrize("args,words", [
    (["--seeds", "a-b"], ["--seeds", "'a-b'"]),
    (["--seeds", "5-2"], ["--seeds", "5-2"]),
    (["--seeds", "1,1"], ["--seeds", "1 appears twice"]),
    (["--seeds", "1,,2"], ["--seeds", "commas"]),
    (["--algo", "sarsa,td-lambda"], ["--algo", "td-lambda", "q-learning"]),
    (["--algo", "sarsa,sarsa"], ["--algo", "sarsa appears twice"]),
    (["--epsilon", "0.1,2"], ["--epsilon", "[0, 1]", "2"]),
    (["--set", "alpha=0.5,0"], ["--set alpha", "(0, 1]"]),
    (["--set", "nonsense=1,2"], ["nonsense", "expected one of"]),
    (["--set", "alpha"], ["NAME=VALUE"]),
    (["--episodes", "0"], ["--episodes", "1"]),
    (["--workers", "0"], ["--workers", ">= 1"]),
    (["--ray-address", "127.0.0.1:1"], ["--ray-address", "--backend ray"]),
])
def test_bad_input_exits_2_with_one_line_before_anything_starts(tmp_path, args, words):
    out = tmp_path / "out"
    assert_one_line_error(sweep("cliff", "--out", str(out), "--quiet", *args), *words)
    assert not out.exists()


def test_ray_backend_without_ray_says_how_to_install_it(tmp_path):
    code = ("import sys; sys.modules['ray'] = None\n"  # as if the extra were not installed
            "from rlplay.cli import main\n"
            f"raise SystemExit(main(['sweep', 'cliff', '--backend', 'ray', '--out', {str(tmp_path / 'o')!r}]))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert_one_line_error(done, "--backend ray", "pip install 'rlplay[ray]'")
    assert not (tmp_path / "o").exists()


def test_sweep_help_is_light():
    assert "--seeds" in sweep("--help").stdout
    traced = subprocess.run([*RLPLAY[:1], "-X", "importtime", *RLPLAY[1:], "sweep", "--help"], capture_output=True,
                            text=True, timeout=60)
    modules = {line.rsplit("|", 1)[-1].strip().split(".")[0] for line in traced.stderr.splitlines() if "|" in line}
    assert "rlplay" in modules and not modules & {"torch", "textual", "ray", "scipy"}


# --- runs: same bytes as train, the folder, the report ---------------------------------------
def test_every_run_writes_the_metrics_train_writes_and_the_report_covers_them(tmp_path):
    out = tmp_path / "sweep"
    done = sweep("gridworld", "--algo", "q-learning,sarsa", "--epsilon", "0.1,0.3", "--seeds", "0-1",
                 "--episodes", "60", "--eval-every", "400", "--eval-episodes", "3", "--workers", "2", "--out", str(out))
    assert done.returncode == 0, done.stderr
    records = lines(out / "runs.jsonl")
    assert len(records) == 8 and len({r["run_id"] for r in records}) == 8
    assert sorted(p.name for p in (out / "metrics").iterdir()) == sorted(f"{r['run_id']}.jsonl" for r in records)
    for algo, epsilon, seed in (("sarsa", "0.3", "1"), ("q-learning", "0.1", "0")):
        record = next(r for r in records if r["labels"] == {"algo": algo, "epsilon": epsilon, "seed": int(seed)})
        theirs = tmp_path / f"train-{algo}.jsonl"
        trained = rlplay("train", "gridworld", "--algo", algo, "--epsilon", epsilon, "--seed", seed, "--episodes", "60",
                         "--eval-every", "400", "--eval-episodes", "3", "--metrics", str(theirs), "--json", "--quiet")
        assert trained.returncode == 0, trained.stderr
        assert (out / record["metrics"]).read_bytes() == theirs.read_bytes()
        summary = json.loads(trained.stdout.splitlines()[-1])
        timings = {"wall_seconds", "steps_per_second", "eval_seconds"}
        assert {k: v for k, v in summary.items() if k not in timings} == \
               {k: v for k, v in record.items() if k in summary and k not in timings}
    assert any('"eval"' in line for line in (out / records[0]["metrics"]).read_text().splitlines())
    csv = (out / "summary.csv").read_text().splitlines()
    assert csv[0] == ("algo,epsilon,runs,failed,mean,iqm,ci_low,ci_high,solve_rate,median_solved_at_steps,"
                      "median_wall_seconds,online_iqm,online_ci_low,online_ci_high")
    assert len(csv) == 5 and csv[1].startswith("q-learning,0.1,2,0,")
    identity = json.loads((out / "sweep.json").read_text())
    assert identity["seeds"] == [0, 1] and identity["sets"] == {"epsilon": ["0.1", "0.3"]}
    assert "gridworld · 8 runs" in done.stdout and "IQM" in done.stdout and "env steps" in done.stdout
    assert "online IQM" in done.stdout  # the return while learning, beside the greedy score
    assert done.stdout.count("q-learning") >= 2 and "sarsa epsilon=0.3 (2 seeds)" in done.stdout


def test_json_prints_the_summary_instead(tmp_path):
    done = sweep("cliff", "--algo", "q-learning", "--seeds", "0-2", "--episodes", "300", "--json", "--quiet",
                 "--out", str(tmp_path / "o"))
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout.strip().splitlines()[-1])
    assert (data["runs"], data["finished"], data["failed"], data["interrupted"]) == (3, 3, 0, False)
    (config,) = data["configurations"]
    assert config["labels"] == {"algo": "q-learning"} and config["runs"] == 3
    assert config["iqm"] == config["mean"] == -13.0 and config["solve_rate"] == 1.0
    assert config["ci_low"] <= config["iqm"] <= config["ci_high"]


def test_a_run_that_fails_is_recorded_and_the_rest_finish(tmp_path):
    # lr 1e30 makes DQN's loss NaN right after its first gradient steps: a divergence found late.
    out = tmp_path / "o"
    done = sweep("gridworld", "--algo", "dqn", "--lr", "1e30,1e-3", "--seeds", "0", "--episodes", "25",
                 "--eval-episodes", "1", "--workers", "2", "--out", str(out))
    assert done.returncode == 1, done.stderr
    records = {r["labels"]["lr"]: r for r in lines(out / "runs.jsonl")}
    assert "diverged" in records["1e30"]["error"] and "error" not in records["1e-3"]
    assert records["1e-3"]["episodes"] == 25
    assert "dqn__lr=1e30__seed=0 failed" in done.stderr and "diverged" in done.stderr
    assert "failed" in done.stdout  # the table's column


# --- the folder and --resume -----------------------------------------------------------------
def test_an_existing_sweep_needs_resume_and_resume_needs_the_same_sweep(tmp_path):
    out = str(tmp_path / "o")
    base = ["cliff", "--algo", "q-learning", "--seeds", "0-1", "--episodes", "50", "--quiet", "--out", out]
    assert sweep(*base).returncode == 0
    assert_one_line_error(sweep(*base), "already holds a sweep", "--resume")
    assert_one_line_error(sweep(*base[:4], "0-2", *base[5:], "--resume"), "--resume", "seeds 0-1 there", "0-2 here")
    assert_one_line_error(sweep(*base, "--resume", "--episodes", "60"), "--resume", "budget")
    assert_one_line_error(sweep(*base, "--resume", "--epsilon", "0.2"), "--resume", "sets")
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    assert_one_line_error(sweep(*base[:-1], str(tmp_path / "other")), "not empty")


def test_resume_runs_only_what_is_missing_and_keeps_what_finished(tmp_path):
    args = ["cliff", "--algo", "sarsa,q-learning", "--seeds", "0-2", "--episodes", "40", "--quiet", "--json",
            "--workers", "1", "--out", str(tmp_path / "o")]
    spec = SweepSpec.from_scene("cliff", algos=("sarsa", "q-learning"), seeds=(0, 1, 2), budget={"episodes": 40})
    runs = spec.check()
    store = SweepDir(tmp_path / "o")
    store.open(spec.identity(), resume=False)
    recorded: list[dict] = []
    backend = LocalBackend(1)
    try:  # stop once two runs are in, as a Ctrl-C would
        result = run_sweep(runs, backend, store, stop=lambda: len(recorded) >= 2, on_record=recorded.append)
    finally:
        backend.close()
    assert result.stopped and len(result.recorded) == 2 and result.not_started >= 3
    before = (tmp_path / "o" / "runs.jsonl").read_bytes()
    with open(tmp_path / "o" / "runs.jsonl", "ab") as f:
        f.write(b'{"run_id": "sarsa__seed=2", "lab')  # a line torn by a crash mid-write
    done = sweep(*args, "--resume")
    assert done.returncode == 0, done.stderr
    after = (tmp_path / "o" / "runs.jsonl").read_bytes()
    assert after.startswith(before)
    ids = [r["run_id"] for r in lines(tmp_path / "o" / "runs.jsonl")]
    assert sorted(ids) == sorted(run_id(r.labels) for r in runs)  # each once, the torn one run again
    assert json.loads(done.stdout.splitlines()[-1])["finished"] == 6


# --- Ctrl-C ----------------------------------------------------------------------------------
def test_ctrl_c_cancels_runs_in_flight_keeps_the_rest_and_leaves_no_process(tmp_path):
    out = tmp_path / "o"
    proc = subprocess.Popen([*RLPLAY, "sweep", "maze", "--algo", "q-learning", "--seeds", "0-5", "--episodes", "100000000",
                             "--workers", "2", "--quiet", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while len(workers(proc.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        seen = children(proc.pid)  # the workers and multiprocessing's resource tracker
        assert len(workers(proc.pid)) == 2, seen
        time.sleep(0.5)  # the workers are training now
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "2 runs in flight cancelled, 4 not started" in err
    deadline = time.monotonic() + 10  # children are reaped by init as soon as they exit
    while alive(seen) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert alive(seen) == []
    assert not (out / "runs.jsonl").exists()  # nothing finished, and nothing half-run was recorded
    assert json.loads((out / "sweep.json").read_text())["scene"] == "maze"
