"""What a first-time user sees after the first `space`: how soon the first episodes end at the
pace `rlplay play` starts each world at (rlplay.tui.pace), over random seeds.

Steps are counted headless (the same session the playground trains), seconds are steps / pace:
the playground keeps that pace on a schedule, so this is what the screen shows unless the
machine cannot keep up (a tmux run checks that; see the README's "A pace to watch").

    python benchmarks/first_episodes.py [--seeds 20] [--scenes gridworld,cliff,...]
"""

from __future__ import annotations

import argparse
import random

import numpy as np

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene
from rlplay.tui.pace import default_speed

SCENES = "gridworld,cliff,frozenlake,frozenlake8x8,windy,dyna-maze,maze,cartpole"
EPISODES = 3
CAP = 20_000  # steps: a seed whose episodes take longer counts as not seen


def steps_to_episodes(scene, seed: int, episodes: int = EPISODES) -> list[int]:
    """The step at which each of the first ``episodes`` episodes ended (CAP where it did not)."""
    session = Session(scene, seed=seed)
    ends, steps = [], 0
    while len(ends) < episodes and steps < CAP:
        steps += 1
        if session.step().episode is not None:
            ends.append(steps)
    return ends + [CAP] * (episodes - len(ends))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--scenes", default=SCENES)
    args = parser.parse_args()
    seeds = random.Random().sample(range(1_000_000), args.seeds)  # drawn at random: never a chosen one
    print(f"seeds: {seeds}")
    print(f"{'scene':14} {'pace':>6} {'1st ends (s)':>13} {'3rd ends (s)':>13} {'3rd, worst':>11} {'3 seen in 10 s':>15}")
    for name in args.scenes.split(","):
        scene = load_scene(name)
        pace = default_speed(scene)
        ends = np.array([steps_to_episodes(scene, seed) for seed in seeds], dtype=float)
        if pace is None:
            print(f"{name:14} {'max':>6}  (flat out)")
            continue
        seconds = ends / pace
        seen = float(np.mean(seconds[:, EPISODES - 1] <= 10.0))
        print(f"{name:14} {pace:>4g}/s {np.median(seconds[:, 0]):>13.1f} {np.median(seconds[:, -1]):>13.1f} "
              f"{seconds[:, -1].max():>11.1f} {seen:>14.0%}")


if __name__ == "__main__":
    main()
