"""Figure 9.2 (right): n-step semi-gradient TD with state aggregation (20 groups of 50 states) on
the 1000-state random walk; the RMS error over the first 10 episodes and over runs, for
n = 1, 2, 4, … 512 and α from 0 to 1.

rlplay: the ``random-walk-1000`` scene with ``n-step-semi-gradient-td`` (w starts at 0), its
error after each episode against the exact values from the model. The reference: the book's
n-step TD pseudocode written here over the 20 group values, with its own walk and random numbers.
The error is the plain RMS over the 1000 states (as Figure 7.2's over its 19), not √VE.

    python benchmarks/book_figures.py --only 9.2-right --seeds 100 --rw1000-runs 100
"""

from __future__ import annotations

import time

import numpy as np

from rlplay.core.envs import random_walk_1000 as rw
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

GROUPS, EPISODES = 20, 10
NS = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512)
ALPHAS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)


def options(parser) -> None:
    parser.add_argument("--rw1000-runs", type=int, default=10, help="runs per point of Figure 9.2 right (the book: 100)")


def plain_rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean((values - rw.true_values()) ** 2)))


def reference_runs(n: int, alpha: float, runs: int, rng) -> list[float]:
    """Each run's error averaged over its first 10 episodes: the book's n-step TD loop (T, τ)."""
    size, out = rw.N_STATES // GROUPS, []
    for _ in range(runs):
        g = np.zeros(GROUPS)
        errors = 0.0
        for _ in range(EPISODES):
            states, rewards, T, t, s = [rw.START], [0.0], np.inf, 0, rw.START
            while True:
                if t < T:
                    s += int(rng.integers(1, rw.JUMP + 1)) * (1 if rng.random() < 0.5 else -1)
                    reward = -1.0 if s < 0 else 1.0 if s >= rw.N_STATES else 0.0
                    states.append(s)
                    rewards.append(reward)
                    if reward != 0.0:
                        T = t + 1
                tau = t - n + 1
                if tau >= 0:
                    G = sum(rewards[tau + 1:int(min(tau + n, T)) + 1])
                    if tau + n < T:
                        G += g[states[tau + n] // size]
                    g[states[tau] // size] += alpha * (G - g[states[tau] // size])
                if tau == T - 1:
                    break
                t += 1
            errors += plain_rms(np.repeat(g, size))
        out.append(errors / EPISODES)
    return out


def rlplay_runs(n: int, alpha: float, seeds: list[int]) -> list[float]:
    scene, out = load_scene("random-walk-1000"), []
    for seed in seeds:
        if alpha == 0.0:  # no learning: v̂ stays 0 (α must be > 0 in rlplay)
            out.append(plain_rms(np.zeros(rw.N_STATES)))
            continue
        session = Session(scene, algo="n-step-semi-gradient-td", seed=seed,
                          params={"n": n, "alpha": alpha, "features": "aggregation", "groups": GROUPS})
        errors = []
        session.run(episodes=EPISODES, publish_hz=0, on_episode=lambda _: errors.append(plain_rms(session.agent.view(0).values)))
        out.append(sum(errors) / EPISODES)
    return out


def figure_9_2_right(seeds, args) -> None:
    runs = min(args.rw1000_runs, len(seeds))
    rng = np.random.default_rng()
    print(f"Figure 9.2 right: n-step semi-gradient TD, {GROUPS} groups of {rw.N_STATES // GROUPS} states; RMS over the"
          f" first {EPISODES} episodes, mean over {runs} runs, rlplay | reference (± their standard errors, largest in the row)"
          " (the book: 100 runs; its curves have Figure 7.2's shape, an intermediate n lowest)")
    print("  n     " + "  ".join(f"α={a:<9}" for a in ALPHAS))
    for n in NS:
        t0, cells, spread = time.perf_counter(), [], 0.0
        for a in ALPHAS:
            ours, ref = rlplay_runs(n, a, seeds[:runs]), reference_runs(n, a, runs, rng)
            spread = max(spread, np.std(ours) / np.sqrt(runs), np.std(ref) / np.sqrt(runs))
            cells.append(f"{np.mean(ours):.3f}|{np.mean(ref):.3f}")
        print(f"  {n:<5} " + "  ".join(f"{c:11}" for c in cells) + f"  ±{spread:.3f} ({time.perf_counter() - t0:.0f} s)", flush=True)


FIGURES = {"9.2-right": figure_9_2_right}
