"""The exact optimum of open mazes: the vectorised solver against the one it replaced, same run.

For each size, a generated open maze (``open_maze_scene``, 15% walls, seed 0) is solved the way a
session asks for it (the agent's γ, the evaluation cap as the step limit) by
``rlplay.core.optimum.solve`` and by the former implementation kept as the tests' oracle
(``tests/support/optimum_reference.py``); the two must agree to the bit. Prints the median
seconds of each over --repeats runs and the ratio old/new.

    python benchmarks/optimum_speed.py [--sizes 20,60,120] [--repeats 3] [--old-repeats 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "support"))

from optimum_reference import solve_reference  # noqa: E402

from rlplay.core import optimum  # noqa: E402
from rlplay.core.envs import GridWorld  # noqa: E402
from rlplay.core.run.greedy import EVAL_CAP  # noqa: E402
from rlplay.core.world.mazes import open_maze_scene  # noqa: E402

GAMMA = 0.99  # the TD agents' default γ


def timed(solver, model, start, repeats: int) -> tuple[float, optimum.Optimum]:
    seconds, found = [], None
    for _ in range(repeats):
        began = time.perf_counter()
        found = solver(model, start, GAMMA, EVAL_CAP)
        seconds.append(time.perf_counter() - began)
    return statistics.median(seconds), found


def same(a: optimum.Optimum, b: optimum.Optimum) -> bool:
    arrays = ("values", "q", "optimal", "reachable", "start")
    return (all(getattr(a, f).tobytes() == getattr(b, f).tobytes() for f in arrays)
            and a.best_return == b.best_return and a.converged == b.converged)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="20,60,120")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--old-repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; γ {GAMMA}, step limit {EVAL_CAP}")
    print(f"{'maze':>8} {'states':>7} {'reachable':>9} {'new s':>8} {'old s':>8} {'old/new':>8}  identical")
    for size in (int(s) for s in args.sizes.split(",")):
        env = GridWorld(open_maze_scene(size))
        start = np.zeros(len(env.P))
        start[env.start_state] = 1.0
        new_s, new = timed(optimum.solve, env.P, start, args.repeats)
        old_s, old = timed(solve_reference, env.P, start, args.old_repeats)
        print(f"{size:>4}×{size:<3} {len(env.P):>7} {new.n_reachable:>9} {new_s:>8.3f} {old_s:>8.2f} "
              f"{old_s / new_s:>8.1f}  {same(new, old)}", flush=True)


if __name__ == "__main__":
    main()
