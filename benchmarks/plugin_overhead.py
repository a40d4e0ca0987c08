"""The cost of naming an agent by file: `--algo my_q.py:MyQ` against `--algo q-learning`, same code.

The file is a copy of rlplay/core/agents/q_learning.py under another class name, so the two runs
do the same arithmetic (their metrics are byte-identical); any difference in steps per second is
the plugin path's. Runs alternate in one process each, so machine noise hits both alike.
Target: plugin ÷ built-in ≈ 1.00 (the class is resolved once, before the first step).

    python benchmarks/plugin_overhead.py [--steps 200000] [--repeats 7]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def train(algo: str, steps: int, folder: str) -> float:
    out = subprocess.run(
        [sys.executable, "-m", "rlplay", "train", "cliff", "--algo", algo, "--steps", str(steps),
         "--seed", "0", "--quiet", "--json", "--eval-episodes", "0"],
        check=True, capture_output=True, text=True, cwd=folder,
    ).stdout.strip().splitlines()[-1]
    return json.loads(out)["steps_per_second"]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=200_000)
    p.add_argument("--repeats", type=int, default=7)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        with open(os.path.join(ROOT, "rlplay", "core", "agents", "q_learning.py"), encoding="utf-8") as fh:
            text = fh.read().replace("class QLearning", "class MyQ")
        with open(os.path.join(folder, "my_q.py"), "w", encoding="utf-8") as fh:
            fh.write(text)
        runs: dict[str, list[float]] = {"built-in q-learning": [], "file my_q.py:MyQ": []}
        for _ in range(args.repeats):
            runs["built-in q-learning"].append(train("q-learning", args.steps, folder))
            runs["file my_q.py:MyQ"].append(train("my_q.py:MyQ", args.steps, folder))
    med = {k: statistics.median(v) for k, v in runs.items()}
    print(f"env steps per second on the cliff, median of {args.repeats} runs of {args.steps:,} steps")
    for name, value in med.items():
        print(f"  {name:22s} {value:12,.0f}   (range {min(runs[name]):,.0f}–{max(runs[name]):,.0f})")
    print(f"plugin ÷ built-in: {med['file my_q.py:MyQ'] / med['built-in q-learning']:.3f}   (target ≈ 1.00)")


if __name__ == "__main__":
    main()
