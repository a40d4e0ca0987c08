"""Figure 7.2: n-step TD on the 19-state random walk; the RMS error averaged over the first 10
episodes and over runs, for n = 1, 2, 4, … 512 and α from 0 to 1.

rlplay: the ``random-walk-19`` scene's td-prediction agent (V starts at 0), its RMS against the
exact values from the model after each episode. The reference: n-step TD written here (the
book's pseudocode), with its own random numbers, against the exact values −0.9 … 0.9.
"""

from __future__ import annotations

import time

import numpy as np

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

N, EPISODES = 19, 10
NS = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512)
ALPHAS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)


def options(parser) -> None:
    parser.add_argument("--n-step-runs", type=int, default=20, help="runs per point of Figure 7.2 (the book: 100)")


TRUTH = np.arange(-(N - 1), N, 2) / (N + 1)  # −0.9, −0.8, … 0.9: linear from −1 to +1


def reference(n: int, alpha: float, runs: int, rng) -> float:
    total = 0.0
    for _ in range(runs):
        v = np.zeros(N + 2)
        for _ in range(EPISODES):
            states, rewards, s = [N // 2 + 1], [0.0], N // 2 + 1
            T, t = np.inf, 0
            while True:
                if t < T:
                    s = s + (1 if rng.random() < 0.5 else -1)
                    states.append(s)
                    rewards.append(1.0 if s == N + 1 else -1.0 if s == 0 else 0.0)
                    if s in (0, N + 1):
                        T = t + 1
                tau = t - n + 1
                if tau >= 0:
                    G = sum(rewards[i] for i in range(tau + 1, int(min(tau + n, T)) + 1))
                    if tau + n < T:
                        G += v[states[tau + n]]
                    v[states[tau]] += alpha * (G - v[states[tau]])
                if tau == T - 1:
                    break
                t += 1
            total += np.sqrt(np.mean((v[1:-1] - TRUTH) ** 2))
    return total / (runs * EPISODES)


def rlplay_point(n: int, alpha: float, seeds: list[int]) -> float:
    scene, total = load_scene("random-walk-19"), 0.0
    for seed in seeds:
        if alpha == 0.0:  # no learning: V stays 0 (α must be > 0 in rlplay)
            session = Session(scene, seed=seed, params={"n": n, "alpha": 0.5})
            total += EPISODES * session.agent.rms_error()
            continue
        session = Session(scene, seed=seed, params={"n": n, "alpha": alpha})
        errors = []
        session.run(episodes=EPISODES, publish_hz=0, on_episode=lambda _: errors.append(session.agent.rms_error()))
        total += sum(errors)
    return total / (len(seeds) * EPISODES)


def figure_7_2(seeds, args) -> None:
    runs = min(args.n_step_runs, len(seeds))
    rng = np.random.default_rng()
    print(f"Figure 7.2: average RMS over the first {EPISODES} episodes and {runs} runs, rlplay | reference"
          " (the book's figure, read by eye: n = 4 lowest, ≈ 0.25 near α 0.4; n = 1 ≈ 0.3 at its best α near 0.8; large n rise above 0.5 fast)")
    print("  n     " + "  ".join(f"α={a:<9}" for a in ALPHAS))
    for n in NS:
        t0 = time.perf_counter()
        cells = [f"{rlplay_point(n, a, seeds[:runs]):.3f}|{reference(n, a, runs, rng):.3f}" for a in ALPHAS]
        print(f"  {n:<5} " + "  ".join(f"{c:11}" for c in cells) + f"  ({time.perf_counter() - t0:.0f} s)")


FIGURES = {"7.2": figure_7_2}
