"""What random tie-breaking changes in the grid presets: `ties = "first"` against `"random"`.

For each preset, the same seeds (drawn at random unless --seeds is given, and printed) are
trained with each rule on the scene's own budget, evaluating the greedy policy every --every
env steps (1 episode on deterministic worlds, the scene's number on slippery ones). Prints per
rule: the final greedy evaluation (mean over seeds, its spread), how many seeds reach the
scene's `solved` level at the end, and the median training episodes until an evaluation first
reached it; then the ratio random/first of those medians.

    python benchmarks/tie_breaking.py [--scenes gridworld,cliff,maze] [--seeds 20]
"""

from __future__ import annotations

import argparse
import random
import statistics

from rlplay.core.run.training import RunSpec
from rlplay.core.world.scenes import load_scene

EVERY = {"gridworld": 100, "cliff": 500, "maze": 1000, "frozenlake": 1000, "frozenlake8x8": 2000}


def one_run(scene_name: str, ties: str, seed: int) -> tuple[float, int | None]:
    scene = load_scene(scene_name)
    slippery = scene.env.slip > 0
    spec = RunSpec.from_scene(scene, seed=seed, eval_every=EVERY.get(scene_name, 1000),
                              checkpoint_episodes=scene.eval_episodes if slippery else 1)
    if scene.algo not in ("value-iteration",):
        spec = spec.with_(settings=(("ties", "--set ties", ties),))
    session = spec.session()
    solved_at: list[int] = []
    session.run(episodes=scene.episodes, publish_hz=0,
                on_eval=lambda r: solved_at.append(r.episodes) if r.solved and not solved_at else None)
    returns = session.evaluate(scene.eval_episodes)
    return sum(returns) / len(returns), (solved_at[0] if solved_at else None)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default="gridworld,cliff,frozenlake,frozenlake8x8,maze")
    parser.add_argument("--seeds", default="20", help="a count (drawn at random) or a comma list")
    args = parser.parse_args()
    seeds = ([int(s) for s in args.seeds.split(",")] if "," in args.seeds
             else random.SystemRandom().sample(range(100_000), int(args.seeds)))
    print(f"seeds: {','.join(map(str, seeds))}")
    for name in args.scenes.split(","):
        scene = load_scene(name)
        if scene.algo == "value-iteration":
            print(f"{name}: preset is value-iteration (no action-value ties in acting): unchanged")
            continue
        medians = {}
        for ties in ("first", "random"):
            runs = [one_run(name, ties, seed) for seed in seeds]
            finals = [f for f, _ in runs]
            hits = [e for _, e in runs if e is not None]
            solved_end = sum(f >= scene.solved for f in finals) if scene.solved is not None else 0
            medians[ties] = statistics.median(hits) if hits else None
            print(f"{name:14} ties={ties:6}  final eval mean {statistics.mean(finals):8.2f}  "
                  f"(min {min(finals):.1f}, median {statistics.median(finals):.1f}, max {max(finals):.1f})  "
                  f"solved at the end {solved_end}/{len(seeds)}  "
                  f"episodes to first solve: median {medians[ties]} ({len(hits)}/{len(seeds)} ever solved)")
        if medians["first"] and medians["random"]:
            print(f"{name:14} episodes-to-solve ratio random/first: {medians['random'] / medians['first']:.2f}")


if __name__ == "__main__":
    main()
