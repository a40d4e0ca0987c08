"""Ray as a user meets it: a real `ray start --head` on a free port (token authentication on, as
Ray 2.60 starts it where a token exists), then `rlplay sweep` and `rlplay tune` against its address, as the README
says; results equal the local backend's. The head runs with --block in a process group of its
own with its own HOME (its token) and temp folder, and is stopped with it (`ray stop` would stop
every Ray on the machine, another user's too)."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cli_support import RLPLAY, assert_one_line_error

pytestmark = pytest.mark.slow
RAY = str(Path(sys.executable).with_name("ray"))
SWEEP = ["sweep", "cliff", "--algo", "sarsa,q-learning", "--seeds", "0-1", "--episodes", "60", "--quiet", "--json"]
TUNE = ["tune", "cliff", "--algo", "q-learning", "--trials", "3", "--seeds", "2", "--episodes", "40", "--workers", "1",
        "--quiet", "--json"]
TIMINGS = {"wall_seconds", "steps_per_second", "eval_seconds"}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def head(tmp_path_factory):
    home = tmp_path_factory.mktemp("home")
    temp = Path("/tmp") / f"rlplay-ray-{os.getpid()}"  # short: Ray's socket paths must fit 107 bytes
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
    env.update(HOME=str(home), RAY_USAGE_STATS_ENABLED="0")
    # The token a local Ray (`ray.init()`, a sweep without --ray-address) leaves in ~/.ray: with it
    # there, Ray 2.60's `ray start --head` turns token authentication on, as a user meets it.
    subprocess.run([RAY, "get-auth-token", "--generate"], env=env, check=True, capture_output=True, timeout=120)
    port = free_port()
    ports = [str(free_port()) for _ in range(5)]
    process = subprocess.Popen(
        [RAY, "start", "--head", "--port", str(port), "--num-cpus", "2", "--include-dashboard=false", "--block",
         "--disable-usage-stats", f"--temp-dir={temp}", "--node-ip-address", "127.0.0.1",
         "--ray-client-server-port", ports[0], "--node-manager-port", ports[1], "--object-manager-port", ports[2],
         "--metrics-export-port", ports[3], "--dashboard-agent-listen-port", ports[4]],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not _answers(port):
            assert process.poll() is None, process.stdout.read()
            assert time.monotonic() < deadline, "ray start --head did not come up in 120 s"
            time.sleep(0.5)
        time.sleep(2)
        yield {"address": f"127.0.0.1:{port}", "env": env}
    finally:
        os.killpg(process.pid, signal.SIGTERM)  # --block: ray start stops its processes as it ends
        try:
            process.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
        shutil.rmtree(temp, ignore_errors=True)


def _answers(port: int) -> bool:
    try:
        socket.create_connection(("127.0.0.1", port), timeout=1).close()
        return True
    except OSError:
        return False


def run(args: list[str], env: dict, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([*RLPLAY, *args], capture_output=True, text=True, timeout=timeout, env=env,
                          stdin=subprocess.DEVNULL)


def records(folder: Path) -> dict[str, dict]:
    out = {}
    for line in (folder / "runs.jsonl").read_text().splitlines():
        record = json.loads(line)
        out[record["run_id"]] = {k: v for k, v in record.items() if k not in TIMINGS}
    return out


def test_the_readme_s_cluster_sweep_runs_and_equals_the_local_one(head, tmp_path):
    done = run([*SWEEP, "--backend", "ray", "--ray-address", head["address"], "--out", str(tmp_path / "ray")], head["env"])
    assert done.returncode == 0, done.stderr[-3000:]
    local = run([*SWEEP, "--workers", "2", "--out", str(tmp_path / "local")], head["env"])
    assert local.returncode == 0, local.stderr[-3000:]
    assert records(tmp_path / "ray") == records(tmp_path / "local")
    for path in (tmp_path / "local" / "metrics").iterdir():
        assert (tmp_path / "ray" / "metrics" / path.name).read_bytes() == path.read_bytes()


def test_a_study_on_the_cluster_is_the_local_study(head, tmp_path):
    done = run([*TUNE, "--backend", "ray", "--ray-address", head["address"], "--out", str(tmp_path / "ray")], head["env"])
    assert done.returncode == 0, done.stderr[-3000:]
    local = run([*TUNE, "--out", str(tmp_path / "local")], head["env"])
    assert local.returncode == 0, local.stderr[-3000:]
    ours, theirs = json.loads(done.stdout.splitlines()[-1]), json.loads(local.stdout.splitlines()[-1])
    assert ours["history"] == theirs["history"] and ours["best_params"] == theirs["best_params"]
    assert (tmp_path / "ray" / "best.toml").read_text() == (tmp_path / "local" / "best.toml").read_text()


def test_a_cluster_that_refuses_us_says_so_in_one_line(head, tmp_path):
    env = dict(head["env"], RAY_AUTH_MODE="disabled")  # no token sent
    done = run([*SWEEP, "--backend", "ray", "--ray-address", head["address"], "--out", str(tmp_path / "o")], env)
    line = assert_one_line_error(_without_ray_logs(done), "--ray-address", "token", "RAY_AUTH_MODE=token")
    assert "auth_token" in line


def _without_ray_logs(done: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    """Ray's own C++ client logs its retries on stderr before giving up; our message is the last line."""
    kept = [line for line in done.stderr.splitlines() if not line.startswith("[20")]
    return subprocess.CompletedProcess(done.args, done.returncode, done.stdout, "\n".join(kept) + "\n")
