"""Jack's car rental (Example 4.2, Figure 4.2): policy iteration's π0 … π4 and v4.

rlplay: the ``car-rental`` scene's policy-iteration agent (π0 moves nothing; evaluation to θ).
The reference: the same problem written here with dense arrays, each place's day counted out by
its own loop over requests and returns up to --poisson-bound (beyond it the mass is dropped, as
the most-used reproduction does with 11), policy iteration with the first best legal move. The
policies compare by the move made in each state (a move larger than the cars there moves them all).
"""

from __future__ import annotations

import math
import time

import numpy as np

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

SIZE, GAMMA = 21, 0.9


def options(parser) -> None:
    parser.add_argument("--poisson-bound", type=int, default=25, help="the reference's cut-off of the Poisson counts")


def place_day(requests: float, returns: float, bound: int) -> tuple[np.ndarray, np.ndarray]:
    """prob[c, e] and expected income[c, e]·prob for c cars in the morning, e at night."""
    pois = lambda lam, k: math.exp(-lam) * lam ** k / math.factorial(k)  # noqa: E731
    prob, income = np.zeros((SIZE, SIZE)), np.zeros((SIZE, SIZE))
    for c in range(SIZE):
        for asked in range(bound):
            rented = min(asked, c)
            for back in range(bound):
                p = pois(requests, asked) * pois(returns, back)
                e = min(c - rented + back, SIZE - 1)
                prob[c, e] += p
                income[c, e] += p * 10.0 * rented
    return prob, income


def reference(bound: int) -> tuple[list[np.ndarray], np.ndarray]:
    (p1, i1), (p2, i2) = place_day(3.0, 3.0, bound), place_day(4.0, 2.0, bound)
    n1, n2 = np.meshgrid(np.arange(SIZE), np.arange(SIZE), indexing="ij")
    moves = np.arange(-5, 6)
    P, R = np.zeros((SIZE, SIZE, 11, SIZE * SIZE)), np.zeros((SIZE, SIZE, 11))
    legal = np.zeros((SIZE, SIZE, 11), dtype=bool)
    for k, m in enumerate(moves):
        legal[..., k] = (m <= n1) & (-m <= n2)
        c1, c2 = np.minimum(n1 - np.clip(m, -n2, n1), 20), np.minimum(n2 + np.clip(m, -n2, n1), 20)
        P[:, :, k] = np.einsum("abi,abj->abij", p1[c1], p2[c2]).reshape(SIZE, SIZE, -1)
        R[:, :, k] = i1[c1].sum(-1) * p2[c2].sum(-1) + i2[c2].sum(-1) * p1[c1].sum(-1) - 2.0 * abs(m)
    P, R, legal = P.reshape(441, 11, 441), R.reshape(441, 11), legal.reshape(441, 11)
    policy, v, policies = np.full(441, 5), np.zeros(441), []
    while True:
        policies.append(moves[policy].reshape(SIZE, SIZE))
        while True:
            new = R[np.arange(441), policy] + GAMMA * (P[np.arange(441), policy] @ v)
            done = np.abs(new - v).max() < 1e-4
            v = new
            if done:
                break
        q = np.where(legal, R + GAMMA * P @ v, -np.inf)
        best = q.argmax(axis=1)
        if np.array_equal(best, policy):
            return policies, v.reshape(SIZE, SIZE)
        policy = best


def rlplay_policies() -> tuple[list[np.ndarray], np.ndarray, int]:
    session = Session(load_scene("car-rental"), seed=0)
    agent, policies = session.agent, []
    n1, n2 = np.meshgrid(np.arange(SIZE), np.arange(SIZE), indexing="ij")
    made = lambda pi: np.clip(pi.argmax(axis=1).reshape(SIZE, SIZE) - 5, -n2, n1)  # noqa: E731  the move made
    policies.append(made(agent.pi))
    while not agent.stable:
        before = agent.improvements
        session.step()
        if agent.improvements != before and not agent.stable:
            policies.append(made(agent.pi))
    return policies, agent.v.reshape(SIZE, SIZE), agent.sweeps


def draw(policy: np.ndarray) -> list[str]:
    """As the book draws it: cars at the first place up the side (20 at the top), the second across."""
    return [" ".join(f"{m:+d}" if m else " 0" for m in row) for row in policy[::-1]]


def figure_4_2(seeds, args) -> None:
    t0 = time.perf_counter()
    ours, v, sweeps = rlplay_policies()
    t1 = time.perf_counter()
    ref, ref_v = reference(args.poisson_bound)
    print(f"Figure 4.2, Jack's car rental: rlplay policy iteration ({len(ours)} policies, {sweeps} sweeps, {t1 - t0:.0f} s)"
          f" | reference (Poisson cut at {args.poisson_bound}, {len(ref)} policies, {time.perf_counter() - t1:.0f} s)")
    for k in range(max(len(ours), len(ref))):
        if k < len(ours) and k < len(ref):
            print(f"  π{k}: the same move in {int((ours[k] == ref[k]).sum())} of 441 states")
    print(f"  π{len(ours) - 1} (rlplay), first place's cars 20 … 0 down, second's 0 … 20 across:")
    for line in draw(ours[-1]):
        print("    " + line)
    corners = [(0, 0), (0, 20), (20, 0), (10, 10), (20, 20)]
    print("  v (rlplay | reference) at (first, second): " + "  ".join(f"{c}: {v[c]:.1f}|{ref_v[c]:.1f}" for c in corners))
    print(f"  max |v rlplay − v reference| {np.abs(v - ref_v).max():.2f}; v ranges {v.min():.0f} … {v.max():.0f}")
    short, short_v = reference(11)
    print(f"  with the Poisson counts cut at 11 (as the most-used reproduction does): v {short_v.min():.0f} … {short_v.max():.0f},"
          f" π{len(short) - 1} the same move as rlplay's in {int((short[-1] == ours[-1]).sum())} of 441 states")


FIGURES = {"4.2": figure_4_2}
