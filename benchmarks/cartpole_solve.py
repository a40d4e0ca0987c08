"""How fast each deep CartPole preset solves CartPole-v1: env steps and seconds to a greedy mean of 475.

For every preset and seed, train in chunks of ``--eval-every`` env steps; after each chunk a greedy
evaluation (not counted in training time) checks the solve: a quick screen of ``--screen``
episodes, and where that reaches 475, the full ``--eval-episodes`` (100, CartPole's own criterion).
Training stops at the first solve or at the preset's own budget ([train] steps/episodes).

    python benchmarks/cartpole_solve.py                           # every deep preset, seeds 0 1 2
    python benchmarks/cartpole_solve.py --presets cartpole --seeds 0 1 2 3 4
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

from rlplay.core.scenes import load_scene
from rlplay.core.session import Session

PRESETS = ("cartpole", "cartpole-tutorial", "cartpole-reinforce", "cartpole-a2c")
SOLVED = 475.0


def solve(preset: str, seed: int, eval_every: int, screen: int, eval_episodes: int) -> dict:
    scene = load_scene(preset)
    session = Session(scene, seed=seed)
    step_budget = scene.steps or 10**9
    train_seconds = 0.0
    solved_at = None
    while session.total_steps < step_budget and session.stats.episodes < scene.episodes:
        chunk = min(eval_every, step_budget - session.total_steps)
        t0 = time.perf_counter()
        session.run(steps=chunk, episodes=scene.episodes - session.stats.episodes)
        train_seconds += time.perf_counter() - t0
        quick = session.evaluate(screen)
        if sum(quick) / len(quick) >= SOLVED:
            full = session.evaluate(eval_episodes)
            if sum(full) / len(full) >= SOLVED:
                solved_at = (session.total_steps, train_seconds)
                break
    return {"preset": preset, "seed": seed, "solved": solved_at is not None,
            "steps": solved_at[0] if solved_at else None, "seconds": solved_at[1] if solved_at else None,
            "trained": session.total_steps, "rate": session.total_steps / train_seconds if train_seconds else 0.0}


def fmt(x: float | None, spec: str) -> str:
    return "—" if x is None else format(x, spec)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="+", default=list(PRESETS))
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--eval-every", type=int, default=2500, help="env steps between greedy evaluations")
    ap.add_argument("--screen", type=int, default=10, help="quick evaluation episodes before the full one")
    ap.add_argument("--eval-episodes", type=int, default=100)
    args = ap.parse_args(argv)

    print(f"{'preset':<20} {'seed':>4} {'solve steps':>11} {'solve s':>8} {'train steps/s':>13}")
    for preset in args.presets:
        rows = []
        for seed in args.seeds:
            r = solve(preset, seed, args.eval_every, args.screen, args.eval_episodes)
            rows.append(r)
            note = "" if r["solved"] else f"  (not solved in {r['trained']} steps)"
            print(f"{preset:<20} {seed:>4} {fmt(r['steps'], 'd'):>11} {fmt(r['seconds'], '.1f'):>8} {r['rate']:>13.0f}{note}", flush=True)
        solved = [r for r in rows if r["solved"]]
        # A median over all seeds only when every seed solved; otherwise say how many did.
        steps = statistics.median(r["steps"] for r in rows) if len(solved) == len(rows) else None
        secs = statistics.median(r["seconds"] for r in rows) if len(solved) == len(rows) else None
        print(f"{preset:<20} {'med':>4} {fmt(steps, '.0f'):>11} {fmt(secs, '.1f'):>8} {statistics.median(r['rate'] for r in rows):>13.0f}"
              f"  solved {len(solved)}/{len(rows)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
