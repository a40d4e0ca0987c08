"""Example 3.5's gridworld: Figure 3.2 (the random policy's values) and Figure 3.5 (v*).

rlplay: the ``grid-3-5`` scene's policy-evaluation and value-iteration agents, swept to θ. The
reference: the example's dynamics written out here from the book's text (not from rlplay's
model), solved exactly (a linear solve for 3.2, value iteration to 1e-12 for 3.5). The book's
one-decimal numbers are printed beside both.
"""

from __future__ import annotations

import numpy as np

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

BOOK_3_2 = [[3.3, 8.8, 4.4, 5.3, 1.5], [1.5, 3.0, 2.3, 1.9, 0.5], [0.1, 0.7, 0.7, 0.4, -0.4],
            [-1.0, -0.4, -0.4, -0.6, -1.2], [-1.9, -1.3, -1.2, -1.4, -2.0]]
BOOK_3_5 = [[22.0, 24.4, 22.0, 19.4, 17.5], [19.8, 22.0, 19.8, 17.8, 16.0], [17.8, 19.8, 17.8, 16.0, 14.4],
            [16.0, 17.8, 16.0, 14.4, 13.0], [14.4, 16.0, 14.4, 13.0, 11.7]]
GAMMA = 0.9


def example_3_5() -> tuple[np.ndarray, np.ndarray]:
    """next_state[s, a] and reward[s, a] of the 5 × 5 example, from the book's description."""
    nxt, rew = np.zeros((25, 4), dtype=int), np.zeros((25, 4))
    for i in range(5):
        for j in range(5):
            s = 5 * i + j
            for a, (di, dj) in enumerate(((-1, 0), (0, 1), (1, 0), (0, -1))):
                if (i, j) == (0, 1):
                    nxt[s, a], rew[s, a] = 5 * 4 + 1, 10.0  # A → A'
                elif (i, j) == (0, 3):
                    nxt[s, a], rew[s, a] = 5 * 2 + 3, 5.0  # B → B'
                elif 0 <= i + di < 5 and 0 <= j + dj < 5:
                    nxt[s, a] = 5 * (i + di) + j + dj
                else:
                    nxt[s, a], rew[s, a] = s, -1.0  # off the grid: stay, −1
    return nxt, rew


def reference(optimal: bool) -> np.ndarray:
    nxt, rew = example_3_5()
    if not optimal:
        P = np.zeros((25, 25))
        for s in range(25):
            for a in range(4):
                P[s, nxt[s, a]] += 0.25
        return np.linalg.solve(np.eye(25) - GAMMA * P, rew.mean(axis=1)).reshape(5, 5)
    v = np.zeros(25)
    while True:
        new = (rew + GAMMA * v[nxt]).max(axis=1)
        if np.abs(new - v).max() < 1e-12:
            return new.reshape(5, 5)
        v = new


def rlplay_values(algo: str) -> tuple[np.ndarray, int]:
    session = Session(load_scene("grid-3-5"), algo=algo, seed=0)
    while not session.agent.converged:
        session.step()
    return session.agent.view(None).values.reshape(5, 5), session.agent.sweeps


def figure(name: str, algo: str, book: list[list[float]], optimal: bool) -> None:
    ours, sweeps = rlplay_values(algo)
    ref = reference(optimal)
    print(f"{name}: rlplay {algo} ({sweeps} sweeps) | reference (exact) | the book")
    for i in range(5):
        print("  " + "   ".join(f"{ours[i, j]:6.2f} {ref[i, j]:6.2f} {book[i][j]:5.1f}" for j in range(5)))
    same = np.array_equal(np.round(ours, 1), np.array(book))
    print(f"  max |rlplay − reference| {np.abs(ours - ref).max():.1e}; rlplay rounded to one decimal"
          f" {'equals' if same else 'DIFFERS from'} the book's every cell")


def figure_3_2(seeds, args) -> None:
    figure("Figure 3.2, the equiprobable random policy", "policy-evaluation", BOOK_3_2, optimal=False)


def figure_3_5(seeds, args) -> None:
    figure("Figure 3.5, v*", "value-iteration", BOOK_3_5, optimal=True)


FIGURES = {"3.2": figure_3_2, "3.5": figure_3_5}
