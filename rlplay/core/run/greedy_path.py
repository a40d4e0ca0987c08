"""The greedy policy's path from a state, read from the world's model: where it goes, where it ends,
and the loop it walks if it never ends.

On a slippery world the path is the most likely one (each step the most probable next cell), and
:func:`goal_probability` says how likely the greedy policy is to reach a goal within the step
limit, by backward induction over the steps left. Pure functions of the model and an action per
state: nothing here touches an env or the agent's RNG.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

Model = Mapping[int, Mapping[int, Sequence[tuple[float, int, float, bool]]]]


@dataclass(frozen=True)
class GreedyPath:
    """Cells visited (the first one included), and how the walk ended."""

    cells: tuple[int, ...]
    end: str  # "goal", "hole", "cliff", "end" (another ending cell), "loop" or "cap"
    loop_from: int | None = None  # the step at which the loop's first cell was first entered
    goal_probability: float | None = None  # slippery worlds: P(a goal within the step limit)

    @property
    def steps(self) -> int:
        return len(self.cells) - 1

    @property
    def loop(self) -> tuple[int, ...]:
        """The cells of the loop, in walking order (empty if it does not loop)."""
        return () if self.loop_from is None else self.cells[self.loop_from:-1]

    def describe(self) -> str:
        """The status line: "greedy policy loops: 4 cells from step 7", "greedy path: goal in 13 steps"."""
        chance = "" if self.goal_probability is None else f" · P(goal within the step limit) {self.goal_probability:.3f}"
        if self.end == "loop":
            n = len(self.loop)
            return f"greedy policy loops: {n} cell{'' if n == 1 else 's'} from step {self.loop_from}{chance}"
        if self.end == "cap":
            return f"greedy path: still going at the step cap ({self.steps} steps){chance}"
        return f"greedy path: {self.end} in {self.steps} steps{chance}"


def most_likely(outcomes: Sequence[tuple[float, int, float, bool]]) -> tuple[int, bool]:
    """The next state with the highest total probability (ties: the first listed), and whether it ends there."""
    totals: dict[tuple[int, bool], float] = {}
    for p, s2, _, done in outcomes:
        totals[(s2, bool(done))] = totals.get((s2, bool(done)), 0.0) + p
    return max(totals, key=totals.__getitem__)


def greedy_path(model: Model, actions: Sequence[int], start: int, cap: int,
                kind_of: Callable[[int], str] = lambda s: "end") -> GreedyPath:
    """Follow ``actions[s]`` from ``start`` along the most likely outcome, at most ``cap`` steps.

    A state seen before means the walk loops (the model is Markov and the policy fixed, so the
    most likely walk repeats forever). ``kind_of(s)``: the kind of an ending state ("goal", "hole")."""
    cells, seen, s = [int(start)], {int(start): 0}, int(start)
    slippery = any(len(model[s][a]) > 1 for s in model for a in model[s])
    chance = goal_probability(model, actions, start, cap, kind_of) if slippery else None
    for step in range(1, cap + 1):
        s, done = most_likely(model[s][int(actions[s])])
        cells.append(s)
        if done:
            return GreedyPath(tuple(cells), kind_of(s), None, chance)
        if s in seen:
            return GreedyPath(tuple(cells), "loop", seen[s], chance)
        seen[s] = step
    return GreedyPath(tuple(cells), "cap", None, chance)


def goal_probability(model: Model, actions: Sequence[int], start: int, cap: int,
                     kind_of: Callable[[int], str]) -> float:
    """P(the policy's episode ends in a goal within ``cap`` steps), exact, from the model."""
    n = len(model)
    rows = [(s, p, s2, done, kind_of(s2) == "goal") for s in range(n) for p, s2, _, done in model[s][int(actions[s])]]
    src, p, dst, done, goal = (np.array(col) for col in zip(*rows))
    left = np.zeros(n)  # P(goal) with k steps left
    for _ in range(cap):
        left = np.bincount(src, weights=p * np.where(done, goal.astype(float), left[dst]), minlength=n)
    return float(left[int(start)])


def grid_kind(env) -> Callable[[int], str]:
    """A grid world's kind of cell per state (goal, hole, cliff, ...): what a path ends in."""
    kinds = np.asarray(env.unwrapped.kinds).ravel()
    return lambda s: str(kinds[s])


def agent_path(env, agent, start: int | None = None, cap: int = 1000) -> GreedyPath | None:
    """An agent's greedy path on ``env`` (None for a world without a model or discrete states)."""
    world = env.unwrapped
    model = getattr(world, "P", None)
    if model is None:
        return None
    view = agent.view(None)
    actions = view.greedy if view.greedy is not None else [agent.greedy(s) for s in range(len(model))]
    kind_of = grid_kind(env) if hasattr(world, "kinds") else (lambda s: "end")
    first = getattr(world, "start_state", 0) if start is None else start
    return greedy_path(model, list(map(int, actions)), int(first), cap, kind_of)


def greedy_loop(session) -> GreedyPath | None:
    """The session's greedy path from the start if it loops on a world without chance (there the
    greedy evaluation walks that loop to the step cap: why its score is what it is); else None."""
    from rlplay.core.run.greedy import EVAL_CAP

    if session.world.model is None or session.world.n_states is None:
        return None
    path = agent_path(session.env, session.agent, cap=session.step_limit or EVAL_CAP)
    return path if path is not None and path.end == "loop" and path.goal_probability is None else None
