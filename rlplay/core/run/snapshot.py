"""What a session publishes: an immutable :class:`Snapshot` a UI polls, and a hand step's result.

The trainer thread makes them (:meth:`rlplay.core.run.session.Session.publish`); any thread may
read them, so they hold copies, and their arrays are read-only.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Callable, Mapping, NamedTuple

import numpy as np

from rlplay.core.agents.base import AgentView, Transition, Update
from rlplay.core.optimum import Optimum, Report
from rlplay.core.run.evaluation import EvalRecord
from rlplay.core.run.metrics import EpisodeRecord

if TYPE_CHECKING:
    from rlplay.core.run.session import Session


class StepResult(NamedTuple):
    """One hand step: the transition, the update it caused, and the episode it ended (if any)."""

    transition: Transition
    update: Update
    episode: EpisodeRecord | None
    actor: str = "agent"  # "human": a person chose the action


@dataclass(frozen=True)
class Snapshot:
    """An immutable picture of a session, safe to read from any thread."""

    version: int
    scene: str
    algo: str
    seed: int
    episodes: int  # finished episodes
    steps: int  # total env steps
    episode_steps: int  # steps into the current episode
    episode_return: float
    obs: Any  # the current observation
    last_return: float | None
    mean_return_100: float | None
    best_return: float | None
    epsilon: float | None
    steps_per_second: float
    hyperparameters: Mapping[str, Any]
    view: AgentView
    trail: tuple[int, ...]  # states visited this episode (discrete worlds)
    history: tuple[tuple[int, ...], tuple[float, ...]]  # downsampled (episode, mean return)
    markers: tuple[tuple[int, str], ...]  # (episode, "ε=0.05") hyperparameter changes
    human_returns: tuple[tuple[int, float], ...] = ()  # (episode, return) of the episodes a person played
    last_step: StepResult | None = None  # the last hand step, for the inspector
    raw_obs: Any = None  # a discretised env's own observation, so a view can draw the real state (the cart and pole)
    world: Mapping[str, Any] = field(default_factory=dict)  # what a world's own view draws (the bandit's q*): its view_extra()
    evaluations: tuple[tuple[int, ...], tuple[float, ...]] = ((), ())  # (episode, greedy mean) per evaluation
    solved_at_steps: int | None = None
    best_eval: EvalRecord | None = None  # the best evaluation so far
    keeps_best: bool = False  # the best evaluation's state is kept (and is what a save writes)
    kept_eval: EvalRecord | None = None  # the evaluation whose state is kept: what save(best=True) writes
    optimum: Optimum | None = None  # the world's exact optimum, once found (found beside training: OptimumSearch)
    optimum_report: Report | None = None  # the greedy policy against it, while ``report_optimum`` is on
    learning: tuple[int, int] | None = None  # (gradient steps done, of how many) in a round under way


def frozen(obs: Any) -> Any:
    """``obs`` as a snapshot holds it: an array is copied and made read-only."""
    if isinstance(obs, np.ndarray):
        out = obs.copy()
        out.flags.writeable = False
        return out
    return obs


def learning_progress(session: Session, check: Callable[[], bool], period: float) -> Callable[[int, int], None]:
    """An agent's ``progress`` while ``session`` trains for a UI: during a long gradient round (DQN's
    128 steps: 150–300 ms here) the world does not move, so no snapshot would come. Every
    ``period`` the last snapshot is published again saying how far the round is, through ``check``
    (the trainer's own check, which sends it). Its answer waits for the round's end: what is
    learned never depends on it."""
    last = time.perf_counter()

    def progress(done: int, total: int) -> None:
        nonlocal last
        now = time.perf_counter()
        if now - last >= period and done < total:
            last = now
            session.snapshot = replace(session.snapshot, learning=(done, total))
            check()

    return progress
