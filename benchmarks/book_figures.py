"""The textbook results the tabular agents must reproduce, on seeds drawn at random (printed):

  * Figure 8.2 (Dyna maze): steps per episode over the first 50 episodes, averaged over seeds,
    for planning_steps 0, 5 and 50; and the episode from which each curve stays under 20 steps.
  * SARSA(λ = 0.9) against one-step SARSA on the maze-lambda scene: training episodes until the
    greedy policy walks the shortest path (44 steps); medians, spread, and their ratio.
  * Blackjack (Figure 5.2): Monte Carlo with exploring starts after --blackjack-episodes; how
    many of the 200 decision states its greedy policy gets right against the exact optimum
    (dynamic programming, tests/support/blackjack_dp.py) and its exact expected return against the optimum's.

  * Chapters 9, 10, 13 (benchmarks/book/ch09_*.py, ch10_*.py, ch13_*.py): --only ch09,ch10,ch13,
    each with its own defaults (run a chapter's file for its options).

    python benchmarks/book_figures.py [--seeds 30] [--only dyna,lambda,blackjack] [--blackjack-episodes 200000]
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from rlplay.core.envs import make_env
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "support"))
import blackjack_dp  # noqa: E402
from book import ch09_random_walk, ch10_mountain_car, ch13_short_corridor  # noqa: E402

CHAPTERS = {"ch09": (ch09_random_walk.run, 3), "ch10": (ch10_mountain_car.run, 3), "ch13": (ch13_short_corridor.run, 20)}  # seeds each

SHORTEST_MAZE = 44


def figure_8_2(seeds: list[int]) -> None:
    scene = load_scene("dyna-maze")
    print(f"Figure 8.2, Dyna maze: mean steps per episode over {len(seeds)} seeds (the book: 30 runs)")
    for n in (0, 5, 50):
        t0 = time.perf_counter()
        curves = []
        for seed in seeds:
            session = Session(scene, seed=seed, params={"planning_steps": n})
            records = []
            session.run(episodes=50, on_episode=records.append, publish_hz=0)
            curves.append([r.length for r in records])
        mean = np.mean(curves, axis=0)
        under = next((i + 1 for i in range(50) if (mean[i:] < 20).all()), None)
        shown = " ".join(f"{v:.0f}" for v in mean[:12])
        print(f"  planning {n:2}: episodes 1-12: {shown} … episode 50: {mean[-1]:.1f};"
              f" under 20 steps from episode {under}  ({time.perf_counter() - t0:.1f} s)")


def episodes_to_shortest(scene, algo: str, seed: int, cap: int = 400) -> int | None:
    session = Session(scene, algo=algo, seed=seed)
    env = make_env(scene)
    for episode in range(1, cap + 1):
        session.run(episodes=1, publish_hz=0)
        obs, _ = env.reset(seed=0)
        for step in range(1, SHORTEST_MAZE + 1):
            obs, _, terminated, _, _ = env.step(session.agent.greedy(obs))
            if terminated:
                if step == SHORTEST_MAZE:
                    return episode
                break
    return None


def traces_against_one_step(seeds: list[int]) -> None:
    scene = load_scene("maze-lambda")
    print(f"maze-lambda: training episodes until the greedy path is the shortest ({SHORTEST_MAZE} steps), {len(seeds)} seeds")
    medians = {}
    for algo in ("sarsa", "sarsa-lambda", "q-lambda"):
        t0 = time.perf_counter()
        found = [episodes_to_shortest(scene, algo, seed) for seed in seeds]
        hits = [e for e in found if e is not None]
        medians[algo] = statistics.median(hits) if hits else None
        print(f"  {algo:13} median {medians[algo]}, min {min(hits, default=None)}, max {max(hits, default=None)},"
              f" {len(hits)}/{len(seeds)} within 400  ({time.perf_counter() - t0:.1f} s)")
    if medians["sarsa"] and medians["sarsa-lambda"]:
        print(f"  ratio sarsa / sarsa-lambda medians: {medians['sarsa'] / medians['sarsa-lambda']:.1f}")


def blackjack(seeds: list[int], episodes: int) -> None:
    optimum, best = blackjack_dp.optimal_policy(), blackjack_dp.expected_return(None)
    print(f"Blackjack, Monte Carlo ES, {episodes:,} episodes per seed; the optimum's exact return {best:.4f}")
    rights, values = [], []
    for seed in seeds:
        t0 = time.perf_counter()
        session = Session(load_scene("blackjack"), seed=seed)
        session.run(episodes=episodes, publish_hz=0)
        codec = session.env.codec
        policy = lambda obs: session.agent.greedy(codec.index(obs))  # noqa: E731
        rights.append(sum(policy(obs) == action for obs, action in optimum.items()))
        values.append(blackjack_dp.expected_return(policy))
        print(f"  seed {seed}: {rights[-1]}/200 states right, return {values[-1]:.4f} ({time.perf_counter() - t0:.1f} s)")
    print(f"  median {statistics.median(rights)}/200 right (min {min(rights)}), median return {statistics.median(values):.4f}"
          f" (worst {min(values):.4f}); gap to the optimum {best - statistics.median(values):.4f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--only", default="dyna,lambda,blackjack")
    parser.add_argument("--blackjack-episodes", type=int, default=200_000)
    parser.add_argument("--blackjack-seeds", type=int, default=5)
    args = parser.parse_args()
    seeds = random.SystemRandom().sample(range(100_000), args.seeds)
    print(f"seeds: {','.join(map(str, seeds))}")
    parts = args.only.split(",")
    if "dyna" in parts:
        figure_8_2(seeds)
    if "lambda" in parts:
        traces_against_one_step(seeds[:20])
    if "blackjack" in parts:
        blackjack(seeds[:args.blackjack_seeds], args.blackjack_episodes)
    for name, (chapter, n_seeds) in CHAPTERS.items():
        if name in parts:
            chapter(seeds[:n_seeds])


if __name__ == "__main__":
    main()
