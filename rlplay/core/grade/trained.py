"""The grader's checks on trained agents: the greedy policy against the exact optimum, the same
seed twice, and save → load.

Off-policy and model-based references must find π* itself: their greedy action is checked in
every reachable state against Q* (:mod:`rlplay.core.optimum`). On-policy ones (SARSA, Expected
SARSA, Monte Carlo) with a fixed ε converge to the best ε-greedy policy instead (Sutton & Barto
§5.4, 6.4: SARSA's safe path on the cliff), so theirs is checked against that policy's exact
Q, found by value iteration on the ε-greedy backup of the same model.
"""

from __future__ import annotations

import os
import re
import tempfile
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from rlplay.core.grade.checks import Check, guarded
from rlplay.core.optimum import TIE, SparseModel
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene, parse_scene


@dataclass(frozen=True)
class Training:
    scene: str
    params: Mapping[str, Any]
    episodes: int
    max_steps: int | None = None  # a step limit for the cliff (its own has none: a random walk takes long)
    soft: bool = False  # compare with the best ε-greedy policy, not π*
    # "reachable": the greedy action checked in every reachable state, exactly; "goal": the greedy
    # path from the start reaches the goal (sampled on-policy targets never settle everywhere);
    # "safe": it reaches the goal by a longer path than the optimal one along the cliff's edge,
    # as SARSA's does (Sutton & Barto, Example 6.6).
    states: str = "reachable"
    steps: int | None = None  # instead of episodes (the sweeps of model-based agents)
    slip: float | None = None  # another slip for the world (0: FrozenLake without its slipperiness)


CLIFF = {"max_steps": 200}
STILL_LAKE = {"slip": 0.0}  # deterministic: sampled updates settle exactly
TRAINING: dict[str, tuple[Training, ...]] = {
    "q-learning": (Training("cliff", {"epsilon": 1.0, "alpha": 0.5, "gamma": 1.0}, 600, **CLIFF),
                   Training("frozenlake", {"epsilon": 1.0, "alpha": 0.5, "gamma": 0.99}, 2000, **STILL_LAKE)),
    "expected-sarsa": (Training("cliff", {"epsilon": 0.5, "alpha": 1.0, "gamma": 1.0}, 500, soft=True, **CLIFF),
                       Training("frozenlake", {"epsilon": 0.5, "alpha": 1.0, "gamma": 0.99}, 2000, soft=True, **STILL_LAKE)),
    "sarsa": (Training("cliff", {"epsilon": 0.1, "alpha": 0.1, "gamma": 1.0}, 1500, states="safe"),
              Training("frozenlake", {"epsilon": 0.1, "alpha": 0.1, "gamma": 0.99}, 2000, states="goal", **STILL_LAKE)),
    # Monte Carlo on the cliff: its greedy path reached the goal in 7 of 10 seeds after 1000
    # episodes (3 of 10 with ε 0.2, 0 with γ 0.9): too unreliable to grade with; the lake only.
    "monte-carlo": (Training("frozenlake", {"epsilon": 0.1, "gamma": 0.99}, 2000, states="goal", **STILL_LAKE),),
    "value-iteration": (Training("cliff", {"gamma": 1.0}, 0, steps=200, **CLIFF),
                        Training("frozenlake", {"gamma": 0.99}, 0, steps=3000)),
    "policy-evaluation": (Training("cliff", {"gamma": 0.9}, 0, steps=400, **CLIFF),
                          Training("frozenlake", {"gamma": 0.9}, 0, steps=400)),
}


def scene_for(training: Training, algo: str):
    base = load_scene(training.scene)
    text = base.text
    if training.max_steps is not None and "max_steps" not in text:
        text = f"max_steps = {training.max_steps}\n{text}"
    if training.slip is not None:
        text = re.sub(r"(?m)^slip = .*$", f"slip = {training.slip}", text)
    # The scene's own preset belongs to its own algorithm: train this one with the grader's settings.
    return parse_scene(text, source=f"{training.scene} (graded)", name=base.name)


def train(name: str, training: Training, seed: int) -> Session:
    session = Session(scene_for(training, name), algo=name, params=dict(training.params), seed=seed)
    if training.steps:
        session.run(steps=training.steps, publish_hz=0)
    else:
        session.run(episodes=training.episodes, publish_hz=0)
    return session


def soft_q(model: Any, gamma: float, epsilon: float) -> np.ndarray:
    """Q of the best ε-greedy policy: value iteration on V(s) = (1 − ε) max_a Q + ε mean_a Q."""
    m = SparseModel(model)
    v = np.zeros(m.n_states)
    for _ in range(200_000):
        q = m.backup(v, gamma)
        new = (1 - epsilon) * q.max(axis=1) + epsilon * q.mean(axis=1)
        done = float(np.max(np.abs(new - v))) <= 1e-12
        v = new
        if done:
            break
    return m.backup(v, gamma)


def greedy_walk(session: Session, greedy: np.ndarray) -> tuple[list[int], bool]:
    """The greedy policy followed from the start in a deterministic world: the states, and whether
    it ends at a goal (an end with a positive reward or the last step's) before repeating itself."""
    model = session.world.model
    s = int(np.argmax(session.optimum().start))
    path: list[int] = []
    while s not in path:
        path.append(s)
        outcomes = model[s][int(greedy[s])]
        p, s2, r, done = max(outcomes, key=lambda o: o[0])
        if done:
            return path, str(session.env.unwrapped.kinds.flat[s2]) == "goal"
        s = s2
    return path, False


def policy_check(name: str, reference: str, training: Training, seed: int) -> Check:
    world = training.scene + (" (no slip)" if training.slip == 0 else "")
    what = "the best ε-greedy policy's" if training.soft else "optimal"
    title = {"reachable": f"policy: {world}, greedy {'= ' if training.soft else ''}{what} in every reachable state",
             "goal": f"policy: {world}, the greedy path reaches the goal",
             "safe": f"policy: {world}, the greedy path is a safe one, longer than the edge's (Example 6.6)"}[training.states]
    hint = f"train it and look: rlplay play {training.scene} --algo {name} (o marks cells whose action is not optimal)"

    def body() -> Check:
        session = train(name, training, seed)
        opt = session.optimum()
        view = session.agent.view(None)
        greedy = np.asarray(view.greedy if view.greedy is not None else [session.agent.greedy(s) for s in range(len(opt.values))])
        settings = ", ".join(f"{k} {v:g}" for k, v in training.params.items())
        budget = f"{training.steps} steps" if training.steps else f"{training.episodes} episodes"
        after = f"after {budget} ({settings}; seed {seed})"
        if training.states in ("goal", "safe"):
            path, reached = greedy_walk(session, greedy)
            if not reached:
                return Check(title, False, f"it does not reach the goal {after}", hint)
            if training.states == "safe" and len(path) <= round(-opt.best_return):
                return Check(title, False, f"{len(path)} steps along the cliff's edge {after}: that is Q-learning's path",
                             "SARSA bootstraps from the a′ it takes, exploration included, not from max")
            return Check(title, True, f"{len(path)} steps to the goal {after}")
        epsilon = float(training.params.get("epsilon", 0.0))
        q = soft_q(session.world.model, session.gamma, epsilon) if training.soft else np.asarray(opt.q)
        best = q.max(axis=1, keepdims=True)
        good = (q >= best - TIE * np.maximum(1.0, np.abs(best)))[np.arange(len(greedy)), greedy]
        wrong = np.flatnonzero(opt.reachable & ~good)
        detail = f"{opt.n_reachable - len(wrong)} of {opt.n_reachable} states {after}"
        if len(wrong):
            return Check(title, False, detail + f"; wrong in state{'s' * (len(wrong) > 1)} {', '.join(map(str, wrong[:6]))}", hint)
        return Check(title, True, detail)
    return guarded(title, hint, body)


def values_check(name: str, training: Training) -> Check:
    """Policy evaluation: V after its sweeps equals V of the equiprobable random policy, exactly."""
    title = f"values: {training.scene}, V = V of the random policy in every reachable state"
    hint = "V(s) ← Σ_a π(a|s) Σ_s′ p(s′|s,a)[r + γ V(s′)] with π(a|s) = 1/|A|, swept until Δ ≤ θ"

    def body() -> Check:
        session = train(name, training, seed=0)
        opt = session.optimum()
        expected = soft_q(session.world.model, session.gamma, 1.0).mean(axis=1)
        values = session.agent.view(None).values
        if values is None:
            return Check(title, False, "view(None).values is None", hint)
        error = float(np.max(np.abs(np.asarray(values) - expected)[opt.reachable]))
        if error > 1e-6:
            return Check(title, False, f"max |V − V^π| = {error:.3g} after {training.steps} steps", hint)
        return Check(title, True, f"max |V − V^π| = {error:.1e} over {opt.n_reachable} states after {training.steps} steps")
    return guarded(title, hint, body)


def same_seed_check(name: str, training: Training) -> Check:
    title = "same seed twice: the same result"
    hint = "draw every random number from self.rng (seeded), never random/np.random at module level"

    def body() -> Check:
        runs = []
        for _ in range(2):
            session = Session(scene_for(training, name), algo=name, params=dict(training.params), seed=7)
            returns = []
            session.run(episodes=30, publish_hz=0, on_episode=lambda e: returns.append((e.ret, e.length)))
            runs.append((returns, _flat(session.agent.state_dict())))
        if runs[0][0] != runs[1][0]:
            return Check(title, False, "the episodes' returns differ between two runs on seed 7", hint)
        if runs[0][1] != runs[1][1]:
            return Check(title, False, "the learned state differs between two runs on seed 7", hint)
        return Check(title, True, "30 episodes on seed 7, twice: the same returns and learned state")
    return guarded(title, hint, body)


def save_load_check(name: str, training: Training) -> Check:
    title = "save → load: the same greedy actions"
    hint = "state_dict() must return everything learned (numpy arrays, numbers); load_state_dict() puts it back"

    def body() -> Check:
        session = Session(scene_for(training, name), algo=name, params=dict(training.params), seed=3)
        session.run(episodes=30, publish_hz=0)
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "graded.rlplay")
            session.save(path)
            loaded = Session.load(path)
        states = range(session.world.n_states or 0)
        before = [session.agent.greedy(s) for s in states]
        after = [loaded.agent.greedy(s) for s in states]
        differ = [s for s in states if before[s] != after[s]]
        if differ:
            return Check(title, False, f"greedy actions differ after loading in state{'s' * (len(differ) > 1)} {', '.join(map(str, differ[:6]))}", hint)
        return Check(title, True, f"{len(before)} states: the same greedy action after save and load")
    return guarded(title, hint, body)


def _flat(state: Mapping[str, Any]) -> list:
    return [(k, np.asarray(v).tobytes() if isinstance(v, np.ndarray) else repr(v)) for k, v in sorted(state.items())]
