"""The headless CLI with deep agents: same seed, byte-identical --metrics files."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def train(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rlplay", "train", *args, "--quiet", "--json"],
                          capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)


# slow: two deep trainings of thousands of steps per case, each in a process of its own (same seed,
# same metrics in-process, on shorter runs: tests/core/test_deep_agents.py and test_ppo.py).
@pytest.mark.slow
@pytest.mark.parametrize(("scene", "steps"), [("cartpole", 1600), ("cartpole-reinforce", 3000), ("cartpole-a2c", 3000)])
def test_same_seed_gives_byte_identical_metrics_files(tmp_path, scene, steps):
    files = []
    for run in ("a", "b"):
        path = tmp_path / f"{run}.jsonl"
        done = train(scene, "--seed", "5", "--steps", str(steps), "--eval-episodes", "2", "--eval-every", "800",
                     "--checkpoint-episodes", "2", "--keep-best", "--metrics", str(path))
        assert done.returncode == 0, done.stderr
        files.append(path.read_bytes())
    assert files[0] == files[1]
    records = [json.loads(line) for line in files[0].decode().splitlines()]
    assert records and records[-1]["steps"] <= steps
    assert [r["steps"] for r in records if "eval" in r] == list(range(800, steps + 1, 800))  # evaluations included
    assert any("loss" in r for r in records)  # the networks did learn during these runs
