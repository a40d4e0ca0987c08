"""Example 6.2 and Figure 6.2: TD(0) and constant-α Monte Carlo predicting the 5-state random walk.

rlplay: the ``random-walk`` scene's td-prediction and mc-prediction agents (V starts at 0.5), the
RMS error against the exact values from the model after every episode, averaged over runs on
seeds drawn at random. The reference: the same walk and updates written here, with its own
random numbers, against the values 1/6 … 5/6 solved here from the walk's equations.
"""

from __future__ import annotations

import time

import numpy as np

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

N = 5
SHOWN = (0, 1, 10, 25, 50, 75, 100)  # episodes at which the RMS is printed


def options(parser) -> None:
    parser.add_argument("--walk-runs", type=int, default=100, help="runs per curve of Figure 6.2 (the book: 100)")
    parser.add_argument("--batch-runs", type=int, default=20, help="runs per batch-updating curve (the book: 100)")


def true_values() -> np.ndarray:
    """V(s) = Σ 0.5 [r + V(s')] for s = 1 … 5, V(ends) = 0, solved as a linear system."""
    A, b = np.eye(N), np.zeros(N)
    for i in range(N):
        for j, r in ((i - 1, 0.0), (i + 1, 1.0 if i + 1 == N else 0.0)):
            if 0 <= j < N:
                A[i, j] -= 0.5
            b[i] += 0.5 * r
    return np.linalg.solve(A, b)


def reference_rms(method: str, alpha: float, runs: int, episodes: int, rng, batch: bool = False) -> np.ndarray:
    truth, rms = true_values(), np.zeros(episodes + 1)
    for _ in range(runs):
        v = np.full(N + 2, 0.5)
        v[0] = v[-1] = 0.0
        seen: list[tuple[list[int], float]] = []
        rms[0] += np.sqrt(np.mean((v[1:-1] - truth) ** 2))
        for e in range(1, episodes + 1):
            s, states = N // 2 + 1, []
            while 0 < s < N + 1:
                states.append(s)
                s += 1 if rng.random() < 0.5 else -1
            outcome = 1.0 if s == N + 1 else 0.0
            if batch:
                seen.append((states, outcome))
                while True:
                    change = np.zeros(N + 2)
                    for path, ret in seen:
                        for t, x in enumerate(path):
                            target = ret if method == "mc" or t + 1 == len(path) else v[path[t + 1]]
                            change[x] += alpha * (target - v[x])
                    v += change
                    if np.abs(change).sum() < 1e-3:
                        break
            else:
                for t, x in enumerate(states):
                    nxt = states[t + 1] if t + 1 < len(states) else None
                    target = outcome if method == "mc" or nxt is None else v[nxt]
                    v[x] += alpha * (target - v[x])
            rms[e] += np.sqrt(np.mean((v[1:-1] - truth) ** 2))
    return rms / runs


def rlplay_rms(algo: str, alpha: float, seeds: list[int], episodes: int, batch: bool = False) -> np.ndarray:
    scene, rms = load_scene("random-walk"), np.zeros(episodes + 1)
    for seed in seeds:
        session = Session(scene, algo=algo, seed=seed, params={"alpha": alpha, "v_init": 0.5, "batch": batch})
        curve = [session.agent.rms_error()]
        session.run(episodes=episodes, publish_hz=0, on_episode=lambda _: curve.append(session.agent.rms_error()))
        rms += curve
    return rms / len(seeds)


def example_6_2(seeds, args) -> None:
    session = Session(load_scene("random-walk"), seed=seeds[0])
    print(f"Example 6.2 (left), TD(0) α = 0.1, seed {seeds[0]}: V(A) … V(E) after episodes; true values (model) | (here)")
    print(f"  true    model {np.round(session.agent.exact[1:-1], 3)}  here {np.round(true_values(), 3)}")
    done = 0
    for k in (0, 1, 10, 100):
        if k > done:
            session.run(episodes=k - done, publish_hz=0)
        done = k
        print(f"  after {k:3}: {np.round(session.agent.v[1:-1], 3)}  RMS {session.agent.rms_error():.3f}")


def curves(title: str, lines, runs: int, seeds: list[int], batch: bool, episodes: int = 100) -> None:
    rng = np.random.default_rng()
    print(f"{title}: RMS over {runs} runs at episodes {', '.join(map(str, SHOWN))}: rlplay | reference")
    for algo, method, alpha, book in lines:
        t0 = time.perf_counter()
        ours = rlplay_rms(algo, alpha, seeds[:runs], episodes, batch)
        ref = reference_rms(method, alpha, runs, episodes, rng, batch)
        cells = "  ".join(f"{ours[e]:.3f}|{ref[e]:.3f}" for e in SHOWN if e <= episodes)
        print(f"  {method.upper()} α = {alpha:<5} {cells}   (the book's figure, read by eye: {book}; {time.perf_counter() - t0:.0f} s)")


def figure_6_2(seeds, args) -> None:
    example_6_2(seeds, args)
    runs = min(args.walk_runs, len(seeds))
    curves("Figure 6.2 (right of Example 6.2)", [
        ("td-prediction", "td", 0.05, "≈ 0.06 at 100, still falling"), ("td-prediction", "td", 0.1, "≈ 0.07-0.08 at 100"),
        ("td-prediction", "td", 0.15, "≈ 0.1 at 100, the fastest start"), ("mc-prediction", "mc", 0.01, "≈ 0.1 at 100"),
        ("mc-prediction", "mc", 0.02, "≈ 0.1"), ("mc-prediction", "mc", 0.03, "≈ 0.11-0.12"),
        ("mc-prediction", "mc", 0.04, "≈ 0.12-0.13")], runs, seeds, batch=False)
    if runs < args.walk_runs:
        print(f"  ({runs} runs: as many as --seeds; the book averages 100)")


def figure_6_2_batch(seeds, args) -> None:
    runs = min(args.batch_runs, len(seeds))
    curves("Figure 6.2 (batch updating, α = 0.001)", [
        ("td-prediction", "td", 0.001, "TD below MC throughout, ≈ 0.04-0.05 at 100"),
        ("mc-prediction", "mc", 0.001, "≈ 0.08-0.1 at 100")], runs, seeds, batch=True)


FIGURES = {"6.2": figure_6_2, "6.2-batch": figure_6_2_batch}
