"""Blackjack (Figure 5.2): Monte Carlo with exploring starts after --blackjack-episodes; how many
of the 200 decision states its greedy policy gets right against the exact optimum (dynamic
programming, tests/support/blackjack_dp.py) and its exact expected return against the optimum's."""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "support"))
import blackjack_dp  # noqa: E402


def options(parser) -> None:
    parser.add_argument("--blackjack-episodes", type=int, default=200_000)
    parser.add_argument("--blackjack-seeds", type=int, default=5)


def blackjack(seeds: list[int], args) -> None:
    episodes = args.blackjack_episodes
    optimum, best = blackjack_dp.optimal_policy(), blackjack_dp.expected_return(None)
    print(f"Blackjack, Monte Carlo ES, {episodes:,} episodes per seed; the optimum's exact return {best:.4f}")
    rights, values = [], []
    for seed in seeds[:args.blackjack_seeds]:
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


FIGURES = {"blackjack": blackjack}
