"""Figure 8.2 (Dyna maze): steps per episode over the first 50 episodes, averaged over seeds, for
planning_steps 0, 5 and 50; and the episode from which each curve stays under 20 steps."""

from __future__ import annotations

import time

import numpy as np

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene


def figure_8_2(seeds: list[int], args) -> None:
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


FIGURES = {"dyna": figure_8_2}
