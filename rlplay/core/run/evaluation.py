"""Greedy evaluation during training: when to evaluate, what was seen, "solved", the best state kept.

What Stable-Baselines3 splits over ``EvalCallback`` and ``StopTrainingOnRewardThreshold``: every
``every`` env steps the session pauses training and plays ``episodes`` greedy episodes on an env
of their own; the first evaluation whose mean reaches the scene's ``solved`` level sets
``solved_at_steps``; with ``keep_best`` a copy of the learned state of the best evaluation so far
is kept in memory (not a file per evaluation) and put back when training ends.

Seeds: every evaluation episode resets its env with a seed of its own, from one of two streams
that never meet each other or the training env (whose seed is below 2**32): *checkpoint*
episodes (the ones that choose the best state) and *final* episodes (the after-training
evaluation that reports the result), so "best" can't be a lucky draw presented as skill.
"""

from __future__ import annotations

import copy
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Mapping

if TYPE_CHECKING:
    from rlplay.core.world.scenes import Scene

CHECKPOINT, FINAL = 1, 2  # seed streams
_STREAM = 2**96  # far above any training seed, and above run seed × 2**32
MAX_RECORDS = 5000  # evaluations kept for plots; a 10-million-step run at every 2,500 steps has 4,000


def episode_seed(run_seed: int, stream: int, index: int) -> int:
    """The reset seed of evaluation episode ``index`` of ``stream`` for a run seeded ``run_seed``."""
    return stream * _STREAM + run_seed * 2**32 + index


@dataclass(frozen=True)
class EvalPlan:
    """When and how to evaluate while training; the defaults evaluate never."""

    every: int | None = None  # env steps between evaluations (None: none while training)
    episodes: int = 10  # greedy episodes per evaluation
    solved: float | None = None  # a mean at or above this is "solved"
    stop_on_solved: bool = False
    stop_at: float | None = None  # the level that stops training, where not ``solved`` (a margin above it)
    keep_best: bool = False
    keep_from: float | None = None  # keep-best keeps only an evaluation at or above this level (None: any)
    max_return: float | None = None  # the most one episode can return (None: every evaluation plays all its episodes)


def eval_plan(scene: Scene, **changes: Any) -> EvalPlan:
    """The scene's evaluation plan, with ``changes`` (None values ignored) on top."""
    plan = {"every": scene.eval_every, "episodes": scene.checkpoint_episodes or scene.eval_episodes or 10,
            "solved": scene.solved, "stop_on_solved": scene.stop_on_solved, "stop_at": scene.stop_at,
            "keep_best": scene.keep_best, "keep_from": scene.keep_from, "max_return": scene.max_return}
    plan.update({k: v for k, v in changes.items() if v is not None})
    return EvalPlan(**plan)


@dataclass(frozen=True, slots=True)
class EvalRecord:
    """One evaluation while training."""

    index: int  # 1-based
    steps: int  # env steps trained when it ran
    episodes: int  # training episodes finished when it ran
    mean: float
    low: float
    high: float
    n: int  # greedy episodes played
    solved: bool

    def to_json(self) -> dict:
        # "eval" (never in an episode line) marks an evaluation line in a --metrics file.
        return {"eval": self.index, "steps": self.steps, "episodes": self.episodes, "mean_return": self.mean,
                "min_return": self.low, "max_return": self.high, "eval_episodes": self.n, "solved": self.solved}


class Evaluations:
    """A session's evaluations so far, the best one, and the state it had."""

    def __init__(self, plan: EvalPlan | None = None) -> None:
        self.plan = plan or EvalPlan()
        self.records: deque[EvalRecord] = deque(maxlen=MAX_RECORDS)
        self.count = 0
        self.episodes_played = 0  # checkpoint-stream episodes used so far (the next seed index)
        self.seconds = 0.0  # time spent evaluating: not training time
        self.best: EvalRecord | None = None
        self.best_state: dict[str, Any] | None = None
        self.best_counters: tuple[int, int] | None = None  # (episodes, steps) when the best state was kept
        # The evaluation best_state is from: the best, unless keep_best was off when a better one ran.
        self.kept: EvalRecord | None = None
        self.solved_at_steps: int | None = None
        self.stop_level_reached = False  # an evaluation reached the plan's stop_at
        self.restarts: list = []  # RestartRecord (rlplay.core.run.restarts), in order
        self.next_at: int | None = None
        self.schedule(0)

    def schedule(self, steps: int) -> None:
        """Set the next evaluation to the first multiple of ``every`` after ``steps``."""
        every = self.plan.every
        self.next_at = None if not every else (steps // every + 1) * every

    def set_plan(self, plan: EvalPlan, steps: int) -> None:
        self.plan = plan
        self.schedule(steps)

    def due(self, steps: int) -> bool:
        return self.next_at is not None and steps >= self.next_at

    def add(self, returns: list[float], steps: int, episodes: int, state: Mapping[str, Any] | None) -> EvalRecord:
        """Record an evaluation; ``state`` (the agent's state_dict) is copied if this is the best so far
        of those made with keep_best on (with it on throughout: the best so far)."""
        plan = self.plan
        mean = sum(returns) / len(returns)
        self.count += 1
        self.episodes_played += len(returns)
        # Solved only on the full count: one stopped once decided (max_return) never is.
        solved = plan.solved is not None and mean >= plan.solved and len(returns) >= plan.episodes
        record = EvalRecord(self.count, steps, episodes, mean, min(returns), max(returns), len(returns), solved)
        self.records.append(record)
        if record.solved and self.solved_at_steps is None:
            self.solved_at_steps = steps
        if plan.stop_at is not None and mean >= plan.stop_at and len(returns) >= plan.episodes:
            self.stop_level_reached = True
        if self.best is None or mean > self.best.mean:
            self.best = record
        if plan.keep_best and state is not None and self._may_keep(mean):
            self.best_state = copy.deepcopy(dict(state))  # tensors and arrays copied, not shared
            self.best_counters = (episodes, steps)
            self.kept = record
        self.schedule(steps)
        return record

    @property
    def decider(self) -> Callable[[list[float]], bool] | None:
        """What tells an evaluation it may stop early (None: the plan has no max_return, it plays all)."""
        return self.decided if self.plan.max_return is not None else None

    def decided(self, returns: list[float]) -> bool:
        """True once the rest of this evaluation's episodes cannot change what it decides: even if each
        returned ``max_return``, it would neither reach the solved level (not reached before) nor beat
        the kept best. Its mean is then that of the episodes played: never solved, never kept."""
        plan = self.plan
        ceiling = (sum(returns) + (plan.episodes - len(returns)) * plan.max_return) / plan.episodes
        may_solve = plan.solved is not None and self.solved_at_steps is None and ceiling >= plan.solved
        may_solve |= plan.stop_at is not None and not self.stop_level_reached and ceiling >= plan.stop_at
        may_be_kept = plan.keep_best and self._may_keep(ceiling)
        return not (may_solve or may_be_kept)

    def _may_keep(self, mean: float) -> bool:
        # Against the kept one, not the best: keep_best turned on after a best that cannot be beaten
        # (a solved grid's -8) still keeps an agent. Below keep_from an evaluation is never kept, so a
        # poor one stops at its first wave rather than playing on to beat a poor best.
        keep_from = self.plan.keep_from
        return (keep_from is None or mean >= keep_from) and (self.kept is None or mean > self.kept.mean)

    @property
    def stop_now(self) -> bool:
        if self.plan.stop_at is not None:
            return self.plan.stop_on_solved and self.stop_level_reached
        return self.plan.stop_on_solved and self.solved_at_steps is not None

    def points(self) -> tuple[tuple[int, ...], tuple[float, ...]]:
        """(training episodes, mean greedy return) of every evaluation kept: the reward plot's axes."""
        return tuple(r.episodes for r in self.records), tuple(r.mean for r in self.records)
