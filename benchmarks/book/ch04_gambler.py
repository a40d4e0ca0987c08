"""The Gambler's problem (Example 4.3, Figure 4.3; Exercise 4.9): value iteration sweep by sweep,
and the final policy with every tied optimal stake.

rlplay: the ``gambler`` scene's value-iteration agent, one sweep a step (two-array sweeps, as the
figure's v_k). The reference: value iteration written here over the book's action set less stake
0 (see the scene's description), with its own tie test. Ties: every stake whose q is within
TIE of the best, relative to max(1, |best|): the tolerance rlplay's agents use (1e-9).
"""

from __future__ import annotations

import numpy as np

from rlplay.core.agents.planning import TIE
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene, parse_scene

SHOWN_SWEEPS = (1, 2, 3, 32)
CAPITALS = (10, 25, 40, 50, 60, 75, 90)


def reference_sweeps(p_h: float, theta: float = 1e-12) -> tuple[list[np.ndarray], np.ndarray]:
    """V after each two-array sweep (V(100) = 1 stands for the +1 of reaching it), and the last q."""
    v = np.zeros(101)
    v[100] = 1.0
    history = []
    while True:
        new = v.copy()
        for s in range(1, 100):
            stakes = np.arange(1, min(s, 100 - s) + 1)
            new[s] = (p_h * v[s + stakes] + (1 - p_h) * v[s - stakes]).max()
        history.append(new)
        done = np.abs(new - v).max() < theta
        v = new
        if done:
            return history, v


def reference_ties(p_h: float, v: np.ndarray) -> dict[int, list[int]]:
    ties = {}
    for s in range(1, 100):
        stakes = np.arange(1, min(s, 100 - s) + 1)
        q = p_h * v[s + stakes] + (1 - p_h) * v[s - stakes]
        ties[s] = stakes[q >= q.max() - TIE * max(1.0, abs(q.max()))].tolist()
    return ties


def rlplay_sweeps(p_h: float) -> tuple[dict[int, np.ndarray], dict[int, list[int]], int]:
    text = load_scene("gambler").text.replace("p_h = 0.4", f"p_h = {p_h}")
    session = Session(parse_scene(text, source="gambler", name="gambler"), seed=0)
    agent, shown = session.agent, {}
    while not agent.converged:
        session.step()
        if agent.sweeps in SHOWN_SWEEPS:
            shown[agent.sweeps] = np.array(agent.view(None).values)
    shown["final"] = np.array(agent.view(None).values)
    policy = agent.view(None).policy
    ties = {s: sorted({int(min(a + 1, s, 100 - s)) for a in np.flatnonzero(policy[s] > 0)}) for s in range(1, 100)}
    return shown, ties, agent.sweeps


def figure_p(p_h: float) -> None:
    ours, our_ties, sweeps = rlplay_sweeps(p_h)
    history, v = reference_sweeps(p_h)
    ref_ties = reference_ties(p_h, v)
    print(f"Figure 4.3, p_h = {p_h}: V(s) after sweeps, rlplay | reference; converged after {sweeps} | {len(history)} sweeps")
    print("  sweep   " + "  ".join(f"s={s:<11}" for s in CAPITALS))
    for k in (*SHOWN_SWEEPS, "final"):
        if k != "final" and k > len(history):
            continue
        ref = history[-1] if k == "final" else history[k - 1]
        print(f"  {k!s:7} " + "  ".join(f"{ours[k][s]:.4f}|{ref[s]:.4f}" for s in CAPITALS))
    same = sum(our_ties[s] == ref_ties[s] for s in range(1, 100))
    several = [s for s in range(1, 100) if len(our_ties[s]) > 1]
    print(f"  tied optimal stakes (tolerance {TIE:g}): rlplay's tie sets equal the reference's in {same} of 99 states;"
          f" {len(several)} states have more than one optimal stake")
    for s in (*CAPITALS, *several[:6]):
        print(f"    capital {s:2}: rlplay {our_ties[s]}  reference {ref_ties[s]}")
    print("  smallest optimal stake, capital 1-99: " + " ".join(str(our_ties[s][0]) for s in range(1, 100)))


def figure_4_3(seeds, args) -> None:
    for p_h in (0.4, 0.25, 0.55):
        figure_p(p_h)


FIGURES = {"4.3": figure_4_3}
