"""SARSA(λ = 0.9) against one-step SARSA on the maze-lambda scene: training episodes until the
greedy policy walks the shortest path (44 steps); medians, spread, and their ratio."""

from __future__ import annotations

import statistics
import time

from rlplay.core.envs import make_env
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

SHORTEST_MAZE = 44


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


def traces_against_one_step(seeds: list[int], args) -> None:
    seeds = seeds[:20]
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


FIGURES = {"lambda": traces_against_one_step}
