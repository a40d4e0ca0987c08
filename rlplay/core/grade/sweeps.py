"""Fixed-input checks for the model-based references (one sweep) and Monte Carlo (one episode's returns)."""

from __future__ import annotations

import numpy as np

from rlplay.core.agents.base import Agent, Transition
from rlplay.core.grade import reference as ref
from rlplay.core.grade.checks import EXACT, Check, Failed, build, guarded, read_table, table_world

GAMMA = 0.9

# A small world with every case in it: a slip, a terminal transition into a state that still has
# rewards of its own (a backup that bootstraps from it is wrong), two actions.
MODEL = {
    0: {0: [(0.8, 1, -1.0, False), (0.2, 0, -1.0, False)], 1: [(1.0, 2, 5.0, True)]},
    1: {0: [(1.0, 0, 2.0, False)], 1: [(0.5, 2, 1.0, True), (0.5, 1, 0.0, False)]},
    2: {0: [(1.0, 2, 3.0, False)], 1: [(1.0, 0, 0.0, False)]},
}


def sweep_checks(cls: type[Agent], algo: str) -> list[Check]:
    kind = "max" if algo == "value-iteration" else "mean"
    backup = "max_a" if kind == "max" else "the mean over actions (π random) of"

    def values_after(sweeps: int) -> tuple[np.ndarray, np.ndarray]:
        agent = build(cls, table_world(3, 2, MODEL), {"gamma": GAMMA})
        v = np.zeros(3)
        for _ in range(sweeps):
            agent.learn(Transition(0, 0, -1.0, 1, False, False))
            v = ref.sweep(MODEL, v, GAMMA, kind)
        got = agent.view(None).values
        if got is None:
            raise Failed("view(None).values is None: a model-based agent shows V(s) there")
        return np.asarray(got, dtype=np.float64), v

    def compare(name: str, hint: str, sweeps: int) -> Check:
        def body() -> Check:
            got, expected = values_after(sweeps)
            if got.shape != expected.shape or not np.allclose(got, expected, rtol=0, atol=EXACT):
                return Check(name, False, f"V after {sweeps} sweeps {np.round(got, 6).tolist()}, expected {np.round(expected, 6).tolist()}", hint)
            return Check(name, True, f"V after {sweeps} sweep{'s' * (sweeps > 1)} exact to {EXACT:g}")
        return guarded(name, hint, body)

    return [
        compare("sweep: one learn() backs up every state once", f"V(s) ← {backup} Σ_s′ p(s′|s,a)[r + γ V(s′)], from the old V (two arrays)", 1),
        compare("terminal: no bootstrap from a terminal next state", "an outcome with done = True adds r only: γ V(s′) is 0 there", 3),
    ]


def monte_carlo_checks(cls: type[Agent]) -> list[Check]:
    episode = [Transition(0, 0, -1.0, 1, False, False), Transition(1, 1, 2.0, 0, False, False),
               Transition(0, 0, -1.0, 2, False, False), Transition(2, 3, 10.0, 3, True, False)]
    again = [Transition(0, 0, -3.0, 1, False, False), Transition(1, 1, 0.0, 2, False, False),
             Transition(2, 3, 4.0, 3, True, False)]  # other returns: the second visit averages
    cut = [Transition(1, 2, 1.0, 2, False, False), Transition(2, 1, -2.0, 2, False, True)]  # max Q(2,·) = 10 by then

    def run(name: str, hint: str, episodes: list[list[Transition]]) -> Check:
        def body() -> Check:
            agent = build(cls, table_world(), {"gamma": GAMMA, "epsilon": 0.1})
            alpha = getattr(agent.config, "alpha", None)
            steps, tails = [], []
            for transitions in episodes:
                tails.append(0.0 if transitions[-1].terminated else float(np.max(read_table(agent)[transitions[-1].next_obs])))
                for t in transitions:
                    agent.learn(t)
                agent.end_episode()
                steps.append([(t.obs, t.action, t.reward) for t in transitions])
                expected = ref.first_visit_q(steps, tails, GAMMA, (4, 4), alpha)
                got = read_table(agent)
                if not np.allclose(got, expected, rtol=0, atol=EXACT):
                    s, a = np.argwhere(~np.isclose(got, expected, rtol=0, atol=EXACT))[0]
                    return Check(name, False, f"after episode {len(steps)}: Q({s},{a}) = {got[s, a]:.6g}, expected {expected[s, a]:.6g}", hint)
            return Check(name, True, f"{len(episodes)} episode{'s' * (len(episodes) > 1)} exact to {EXACT:g}")
        return guarded(name, hint, body)

    return [
        run("returns: each first visit moves Q toward its return G",
            "at the episode's end, for each first visit of (s,a): G = r + γ r′ + …, Q ← Q + (G − Q)/N (or α)", [episode, again]),
        run("time limit: a truncated episode's return goes on past the cut",
            "t.truncated: the return continues from s′, so G starts from max_a Q(s′,a), not 0", [episode, cut]),
    ]
