"""Sutton & Barto's Figure 6.3 on the bundled ``windy`` scene: episodes SARSA completes in 8,000 steps.

The book shows about 170; its greedy path, once learned, takes 15 steps (the optimum, which value
iteration finds on the model). This runs the scene's preset on seeds drawn at random (or given)
and prints each seed's episode count and greedy-path length, then the spread, against the book's
170 and the 15-step optimum measured in the same run.

    python benchmarks/windy_episodes.py                   # 20 seeds drawn at random
    python benchmarks/windy_episodes.py --seeds 0 1 2 3
"""

from __future__ import annotations

import argparse
import random
import statistics

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

BOOK_EPISODES = 170
STEPS = 8000


def greedy_path_length(session: Session, cap: int = 1000) -> int | None:
    """Steps of the greedy policy from the start to the goal; None if it never gets there."""
    env = session.env.unwrapped
    state = env.start_state
    for step in range(1, cap + 1):
        _, next_state, _, terminated = env.P[state][session.agent.greedy(state)][0]
        if terminated:
            return step
        state = next_state
    return None


def run(seed: int) -> tuple[int, int | None]:
    session = Session(load_scene("windy"), seed=seed)
    session.run(steps=STEPS)
    return session.stats.episodes, greedy_path_length(session)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="*", help="seeds (default: 20 drawn at random)")
    args = parser.parse_args()
    seeds = args.seeds or random.SystemRandom().sample(range(1_000_000), 20)
    planner = Session(load_scene("windy"), algo="value-iteration", params={"gamma": 1.0})
    while not planner.agent.converged:
        planner.agent.sweep()
    optimum = greedy_path_length(planner)
    counts, paths = [], []
    for seed in seeds:
        episodes, path = run(seed)
        counts.append(episodes)
        paths.append(path)
        print(f"seed {seed:>7}: {episodes} episodes in {STEPS} steps, greedy path {path} steps")
    print(f"episodes in {STEPS} steps over {len(seeds)} seeds: min {min(counts)}, median {statistics.median(counts):g}, "
          f"max {max(counts)}; book {BOOK_EPISODES} (median/book {statistics.median(counts) / BOOK_EPISODES:.2f})")
    found = [p for p in paths if p is not None]
    print(f"greedy path: optimum {optimum} steps (value iteration); SARSA median {statistics.median(found) if found else None}, "
          f"{sum(p == optimum for p in paths)}/{len(paths)} on the optimum, {len(paths) - len(found)} never reach the goal")


if __name__ == "__main__":
    main()
