"""Chapter 9, the 1000-state random walk: rlplay's gradient Monte Carlo and semi-gradient TD(0)
beside references computed exactly from the model, on seeds drawn at random (printed).

The references: the true values v_π; where each method converges (gradient MC: the μ-weighted
best fit of the features; TD(0): its fixed point, section 9.4); and the expected-update curve,
w ← w + α Xᵀ diag(η) (target − X w) once per episode with η the expected visits per episode:
what the average of many runs follows when α is small.

  * Figure 9.1: gradient MC, state aggregation (10 groups), α = 2·10⁻⁵;
  * Figure 9.2 (left): semi-gradient TD(0), the same groups, α = 2·10⁻⁴;
  * Figure 9.5: gradient MC with polynomial (α = 10⁻⁴) and Fourier (α = 5·10⁻⁵) bases of order
    5, 10, 20: √VE (μ-weighted) against episodes.

    python benchmarks/book/ch09_random_walk.py [--seeds 3] [--episodes 20000] [--basis-episodes 5000] [--only 9.1,9.2,9.5]
"""

from __future__ import annotations

import argparse
import random
import time

import numpy as np

from rlplay.core.approx.bases import feature_table
from rlplay.core.envs import random_walk_1000 as rw
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene


SEEDS = 3  # seeds book_figures.py gives this chapter's figures


def expected_curve(x: np.ndarray, alpha: float, episodes: int, td: bool, marks: list[int]) -> dict[int, np.ndarray]:
    """The weights after each of ``marks`` episodes of expected updates (exact, from the model)."""
    p, r = rw.model()
    start = np.zeros(rw.N_STATES)
    start[rw.START] = 1.0
    visits = np.linalg.solve((np.eye(rw.N_STATES) - p).T, start)  # η: expected visits per episode
    v, xt_eta = rw.true_values(), x.T * visits
    w, out = np.zeros(x.shape[1]), {}
    px = p @ x
    for episode in range(1, episodes + 1):
        target = r + px @ w if td else v
        w = w + alpha * xt_eta @ (target - x @ w)
        if episode in marks:
            out[episode] = w.copy()
    return out


def run_rlplay(algo: str, params: dict, seed: int, marks: list[int]) -> dict[int, np.ndarray]:
    session = Session(load_scene("random-walk-1000"), algo=algo, params=params, seed=seed)
    out, done = {}, 0
    for m in marks:
        session.run(episodes=m - done, publish_hz=0)
        done = m
        out[m] = session.agent.w.copy()
    return out


def aggregation_figure(name: str, algo: str, alpha: float, seeds: list[int], episodes: int) -> None:
    x = feature_table("aggregation", rw.N_STATES, groups=10)
    td = algo == "semi-gradient-td"
    limit = rw.td_fixed_point(x) if td else rw.best_weights(x)
    t0 = time.perf_counter()
    ours = np.mean([run_rlplay(algo, {"alpha": alpha}, s, [episodes])[episodes] for s in seeds], axis=0)
    expected = expected_curve(x, alpha, episodes, td, [episodes])[episodes]
    v = rw.true_values()
    print(f"{name}: {algo}, 10 groups of 100 states, α = {alpha:g}, {episodes:,} episodes (the book: 100,000), "
          f"{len(seeds)} seeds ({time.perf_counter() - t0:.0f} s); the value of each group")
    print("    group       " + "".join(f"{g + 1:>7}" for g in range(10)))
    for label, w in (("rlplay", ours), ("expected", expected), ("limit", limit)):
        print(f"    {label:12}" + "".join(f"{value:7.3f}" for value in w) + f"   √VE {rw.rms_error(x @ w):.4f}")
    print("    true v mid  " + "".join(f"{v[100 * g + 50]:7.3f}" for g in range(10)))


def figure_9_5(seeds: list[int], episodes: int) -> None:
    marks = sorted({m for m in (10, 100, 500, 1000, 2000, 5000, episodes) if m <= episodes})
    print(f"Figure 9.5: gradient MC, √VE (μ-weighted) after {', '.join(map(str, marks))} episodes, {len(seeds)} seeds"
          " (the book: 30 runs, 5000 episodes); rlplay mean / expected-update reference; limit: the best fit")
    for kind, alpha in (("polynomial", 1e-4), ("fourier", 5e-5)):
        for order in (5, 10, 20):
            t0 = time.perf_counter()
            x = feature_table(kind, rw.N_STATES, order=order)
            params = {"alpha": alpha, "features": kind, "order": order}
            runs = [run_rlplay("gradient-mc", params, s, marks) for s in seeds]
            expected = expected_curve(x, alpha, episodes, False, marks)
            cells = " ".join(f"{np.mean([rw.rms_error(x @ r[m]) for r in runs]):.3f}/{rw.rms_error(x @ expected[m]):.3f}" for m in marks)
            print(f"    {kind:10} order {order:2}: {cells}   limit {rw.rms_error(x @ rw.best_weights(x)):.4f}"
                  f"  ({time.perf_counter() - t0:.0f} s)", flush=True)


def run(seeds: list[int], episodes: int = 20_000, basis_episodes: int = 5000, only: str = "9.1,9.2,9.5") -> None:
    parts = only.split(",")
    if "9.1" in parts:
        aggregation_figure("Figure 9.1", "gradient-mc", 2e-5, seeds, episodes)
    if "9.2" in parts:
        aggregation_figure("Figure 9.2", "semi-gradient-td", 2e-4, seeds, episodes)
    if "9.5" in parts:
        figure_9_5(seeds, basis_episodes)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--episodes", type=int, default=20_000)
    parser.add_argument("--basis-episodes", type=int, default=5000)
    parser.add_argument("--only", default="9.1,9.2,9.5")
    args = parser.parse_args()
    seeds = random.SystemRandom().sample(range(100_000), args.seeds)
    print(f"seeds: {','.join(map(str, seeds))}")
    run(seeds, args.episodes, args.basis_episodes, args.only)


if __name__ == "__main__":
    main()
