"""What one short run costs a sweep beyond its training: ``rlplay sweep`` of N one-pull bandit runs.

The per-run overhead is the slope of the sweep's wall time over its number of runs (two sweeps,
--runs-small and --runs-large, so start-up and the final report cancel out), times the workers:
the seconds of a worker's time each run costs. Run it on an older tree with
``PYTHONPATH=OLD_TREE python benchmarks/sweep_overhead.py`` for a before/after. Beside it, the same runs trained in one process
by ``run_training`` with no sweep at all (the reference measured in the same run), and the time
``rlplay sweep`` spends reading results back for its table and chart.

    python benchmarks/sweep_overhead.py [--scene bandit] [--runs-small 50] [--runs-large 450] [--workers 1] [--episodes 1]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

from rlplay.core.run.training import RunSpec, run_training


def sweep_seconds(scene: str, runs: int, workers: int, episodes: int) -> float:
    with tempfile.TemporaryDirectory(prefix="rlplay-overhead-") as folder:
        cmd = [sys.executable, "-m", "rlplay", "sweep", scene, "--episodes", str(episodes), "--eval-episodes", "0",
               "--seeds", f"0-{runs - 1}", "--workers", str(workers), "--out", os.path.join(folder, "out"), "--quiet", "--json"]
        t0 = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, text=True)
        seconds = time.perf_counter() - t0
        if done.returncode != 0:
            raise SystemExit(f"sweep failed ({done.returncode}): {done.stderr.strip()[-400:]}")
        return seconds


def in_process_seconds(scene: str, runs: int, episodes: int) -> float:
    """Training alone, its metrics file written as ``rlplay train --metrics`` writes it."""
    spec = RunSpec.from_scene(scene, episodes=episodes, eval_episodes=0)
    with tempfile.TemporaryDirectory(prefix="rlplay-overhead-") as folder:
        t0 = time.perf_counter()
        for seed in range(runs):
            # A new file per run: truncating one file again and again costs ext4 a flush each time.
            run_training(spec.with_(seed=seed), metrics=os.path.join(folder, f"metrics-{seed}.jsonl"))
        return (time.perf_counter() - t0) / runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="bandit")
    parser.add_argument("--runs-small", type=int, default=50)
    parser.add_argument("--runs-large", type=int, default=450)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--episodes", type=int, default=1, help="episodes (pulls) per run")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; {args.workers} worker(s); scene {args.scene}, {args.episodes} episodes a run")
    # The best of --repeat tries of each: the machine is shared, and load only ever adds time.
    small = min(sweep_seconds(args.scene, args.runs_small, args.workers, args.episodes) for _ in range(args.repeat))
    large = min(sweep_seconds(args.scene, args.runs_large, args.workers, args.episodes) for _ in range(args.repeat))
    per_run = (large - small) / (args.runs_large - args.runs_small) * args.workers
    reference = min(in_process_seconds(args.scene, min(args.runs_large, 200), args.episodes) for _ in range(args.repeat))
    print(f"  sweep of {args.runs_small}: {small:.2f} s; of {args.runs_large}: {large:.2f} s")
    print(f"  per run in the sweep: {per_run * 1000:.2f} ms of a worker's time")
    print(f"  reference, run_training alone in one process: {reference * 1000:.2f} ms a run")
    print(f"  sweep overhead beyond training: {(per_run - reference) * 1000:.2f} ms a run (ratio {per_run / reference:.1f}×)")


if __name__ == "__main__":
    main()
