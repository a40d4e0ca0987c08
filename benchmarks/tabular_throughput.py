"""Env steps per second of `rlplay train cliff --algo q-learning` against hand-written loops.

References, measured in the same run:
  * a minimal hand-written Q-learning loop over gymnasium's CliffWalking-v1 (gymnasium.make);
  * the same loop over rlplay's own GridWorld (the cliff scene).
Targets: rlplay >= 2x the gymnasium loop, >= 0.8x the GridWorld loop. Prints medians of --repeats.

    python benchmarks/tabular_throughput.py [--steps 300000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np


def hand_loop(env, steps: int, seed: int = 0, alpha: float = 0.5, gamma: float = 1.0, epsilon: float = 0.1) -> float:
    """The loop a person writes from a textbook: numpy Q-table, ε-greedy, one update per step."""
    rng = np.random.default_rng(seed)
    q = np.zeros((env.observation_space.n, env.action_space.n))
    s, _ = env.reset(seed=seed)
    t0 = time.perf_counter()
    for _ in range(steps):
        a = int(rng.integers(4)) if rng.random() < epsilon else int(np.argmax(q[s]))
        s2, r, term, trunc, _ = env.step(a)
        target = r if term else r + gamma * q[s2].max()
        q[s, a] += alpha * (target - q[s, a])
        s = env.reset()[0] if term or trunc else s2
    return steps / (time.perf_counter() - t0)


def rlplay_train(steps: int) -> float:
    out = subprocess.run(
        [sys.executable, "-m", "rlplay", "train", "cliff", "--algo", "q-learning", "--steps", str(steps),
         "--seed", "0", "--quiet", "--json", "--eval-episodes", "0"],
        check=True, capture_output=True, text=True,
    ).stdout.strip().splitlines()[-1]
    return json.loads(out)["steps_per_second"]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=300_000)
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args()

    import rlplay  # noqa: F401  (registers the GridWorld)
    from rlplay.core.envs import GridWorld

    runs: dict[str, list[float]] = {"rlplay train": [], "hand loop, gymnasium CliffWalking-v1": [], "hand loop, rlplay GridWorld": []}
    for _ in range(args.repeats):  # interleaved, so machine noise hits all three alike
        runs["rlplay train"].append(rlplay_train(args.steps))
        runs["hand loop, gymnasium CliffWalking-v1"].append(hand_loop(gym.make("CliffWalking-v1"), args.steps))
        runs["hand loop, rlplay GridWorld"].append(hand_loop(GridWorld("cliff"), args.steps))
    med = {k: statistics.median(v) for k, v in runs.items()}
    print(f"env steps per second, median of {args.repeats} runs of {args.steps:,} steps")
    for name, value in med.items():
        spread = f"{min(runs[name]):,.0f}–{max(runs[name]):,.0f}"
        print(f"  {name:38s} {value:12,.0f}   (range {spread})")
    ours = med["rlplay train"]
    print(f"ratio vs gymnasium hand loop: {ours / med['hand loop, gymnasium CliffWalking-v1']:.2f}x   (target >= 2)")
    print(f"ratio vs GridWorld hand loop: {ours / med['hand loop, rlplay GridWorld']:.2f}x   (target >= 0.8)")


if __name__ == "__main__":
    main()
