"""The grader's checks on fixed inputs: one update on a fixed transition, ε-greedy rates, one sweep.

Every expected number is the book's arithmetic written out here (:mod:`.reference`), never a
call into rlplay's own agents. An agent is built as a session would build it, its table set
through ``load_state_dict({"q_table": ...})`` and read back through ``view(None)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import gymnasium as gym
import numpy as np

from rlplay.core.agents.base import Agent, Transition, World
from rlplay.core.errors import RlplayError
from rlplay.core.grade import reference as ref
from rlplay.core.params import build_config, specs

EXACT = 1e-9  # tabular arithmetic: the same operations give the same float, give or take rounding
Z = 5.0  # ε-rate bound in standard deviations: a correct agent fails once in ~3 million gradings


@dataclass(frozen=True)
class Check:
    name: str
    passed: bool
    detail: str = ""  # what was measured
    hint: str = ""  # one line for a failure: what to look at


class Failed(Exception):
    """A check that cannot even be run (the agent cannot be built, its table cannot be set)."""


def build(cls: type[Agent], world: World, params: dict[str, Any], seed: int = 0) -> Agent:
    known = specs(cls.Config)
    missing = [name for name in params if name not in known]
    if missing:
        raise Failed(f"its Config has no {', '.join(missing)} (TabularConfig has alpha, gamma, epsilon)")
    try:
        return cls(world, build_config(cls.Config, params), seed=seed)
    except RlplayError as exc:
        raise Failed(f"cannot build it: {exc}") from None


def table_world(n_states: int = 4, n_actions: int = 4, model: Any = None) -> World:
    return World(gym.spaces.Discrete(n_states), gym.spaces.Discrete(n_actions),
                 tuple(f"a{i}" for i in range(n_actions)), model=model)


def set_table(agent: Agent, q: np.ndarray) -> None:
    try:
        agent.load_state_dict({"q_table": q.copy()})
    except Exception as exc:
        raise Failed(f"load_state_dict({{'q_table': …}}) raised {exc.__class__.__name__}: {exc}") from None


def read_table(agent: Agent) -> np.ndarray:
    table = agent.view(None).q_table
    if table is None:
        raise Failed("view(None).q_table is None: a tabular agent shows its Q-table there")
    return np.asarray(table, dtype=np.float64)


def guarded(name: str, hint: str, body: Callable[[], Check]) -> Check:
    """``body``'s check; a check that raised (or could not run) fails with the reason."""
    try:
        return body()
    except Failed as exc:
        return Check(name, False, str(exc), hint)
    except Exception as exc:  # the learner's code raised: that is this check failing
        return Check(name, False, f"{exc.__class__.__name__}: {exc}", hint)


# --- TD control: one update on a fixed transition ----------------------------------------------
ALPHA, GAMMA = 0.5, 0.9


def td_checks(cls: type[Agent], algo: str) -> list[Check]:
    rule = ref.TARGETS[algo]
    flat = np.array([[0.0, 2.0, -1.0, 0.5], [0.3, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0], [1.0, 3.0, -2.0, 0.5]])

    def one(name: str, hint: str, t: Transition, epsilon: float = 0.2, trials: int = 1) -> Check:
        def body() -> Check:
            seen_other = False
            for trial in range(trials):
                agent = build(cls, table_world(), {"alpha": ALPHA, "gamma": GAMMA, "epsilon": epsilon}, seed=trial)
                set_table(agent, flat)
                update = agent.learn(t)
                a_next = update.next_action if update is not None else None
                if rule.needs_next_action and not t.terminated and a_next is None:
                    raise Failed("learn() returned no Update.next_action: SARSA reports the a′ its target used")
                expected = flat.copy()
                target = rule.target(flat, t, GAMMA, epsilon, a_next)
                expected[t.obs, t.action] = ref.td_step(flat[t.obs, t.action], target, ALPHA)
                got = read_table(agent)
                if got.shape != expected.shape or not np.allclose(got, expected, rtol=0, atol=EXACT):
                    wrong = np.argwhere(~np.isclose(got, expected, rtol=0, atol=EXACT)) if got.shape == expected.shape else []
                    where = ", ".join(f"Q({s},{a}) = {got[s, a]:.6g}, expected {expected[s, a]:.6g}" for s, a in wrong[:2])
                    return Check(name, False, where or f"table shape {got.shape}", hint)
                if a_next is not None and a_next != int(np.argmax(flat[t.next_obs])):
                    seen_other = True
                if rule.needs_next_action and not t.terminated and not t.truncated and agent.act(t.next_obs) != a_next:
                    return Check(name, False, f"act(s′) took another action than a′ = {a_next}",
                                 "SARSA's next act() takes the a′ chosen in learn(): on-policy")
            if rule.needs_next_action and trials > 1 and not seen_other:
                return Check(name, False, f"a′ was the greedy action in all {trials} updates (ε = {epsilon})",
                             "a′ must be drawn ε-greedily, as act() draws")
            return Check(name, True, f"{trials} update{'s' * (trials > 1)} exact to {EXACT:g}")
        return guarded(name, hint, body)

    trials = 40  # with ε = 0.5: a sampled a′ (SARSA's) is not the greedy one in some of them
    return [
        one("step size: Q(s,a) moves α × (target − Q(s,a))",
            "Q(s,a) ← Q(s,a) + α (target − Q(s,a)): α scales the TD error, not the target",
            Transition(0, 1, -1.0, 2, False, False)),
        one(f"bootstrap: {rule.says}", rule.hint, Transition(0, 1, -1.0, 3, False, False), epsilon=0.5, trials=trials),
        one("terminal: no bootstrap from a terminal next state",
            "if t.terminated the target is just r: the episode ended, s′ has no value",
            Transition(1, 0, 10.0, 3, True, False)),
        one("time limit: a truncated next state still bootstraps",
            "t.truncated (a time limit) is not t.terminated: s′ still has a value",
            Transition(1, 0, 10.0, 3, False, True), epsilon=0.5, trials=trials),
    ]


# --- ε-greedy rates ------------------------------------------------------------------------------
def epsilon_check(cls: type[Agent], n: int = 20_000, epsilon: float = 0.3) -> Check:
    name = "exploration: ε-greedy action rates"
    hint = "act() takes a uniformly random action with probability ε, else the greedy one"

    def body() -> Check:
        n_actions = 4
        q = np.zeros((4, n_actions))
        q[0] = [0.0, 1.0, -0.5, 0.25]  # one greedy action: 1
        agent = build(cls, table_world(), {"epsilon": epsilon}, seed=12345)
        set_table(agent, q)
        counts = np.bincount([agent.act(0) for _ in range(n)], minlength=n_actions)
        expect = np.full(n_actions, epsilon / n_actions)
        expect[1] += 1 - epsilon
        for a in range(n_actions):
            sd = math.sqrt(n * expect[a] * (1 - expect[a]))
            if abs(counts[a] - n * expect[a]) > Z * sd:
                rates = " ".join(f"{c / n:.3f}" for c in counts)
                return Check(name, False, f"rates {rates} over {n} draws; expected {' '.join(f'{e:.3f}' for e in expect)} (±{Z:g}σ)", hint)
        greedy = build(cls, table_world(), {"epsilon": 0.0}, seed=1)
        set_table(greedy, q)
        if any(greedy.act(0) != 1 for _ in range(2000)):
            return Check(name, False, "with ε = 0 act() did not always take the greedy action", hint)
        return Check(name, True, f"{n} draws within {Z:g}σ of ε/|A| and 1 − ε + ε/|A|; ε = 0 always greedy")
    return guarded(name, hint, body)
