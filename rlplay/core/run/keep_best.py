"""What ``s`` saves, and the keep-best setting that decides it.

With keep-best on and an evaluation's state kept, ``s`` writes that state and its counters: the
agent as it was at its best evaluation, not as it is now. Otherwise it writes the current agent.
The status bar (from a snapshot) and the save job (on the engine thread) use the same rule, so
the bar says what a save writes.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

from rlplay.core.numbers import fmt

if TYPE_CHECKING:
    from rlplay.core.run.evaluation import EvalRecord
    from rlplay.core.run.session import Session
    from rlplay.core.world.scenes import Scene

# Env steps between evaluations when keep-best is turned on in a scene that sets no eval_every:
# a grid learns in a few thousand steps, a gym env in tens of thousands.
GRID_EVAL_EVERY = 1_000
GYM_EVAL_EVERY = 2_500


def default_eval_every(scene: "Scene") -> int:
    return GRID_EVAL_EVERY if scene.is_grid else GYM_EVAL_EVERY


def saved_eval(keeps_best: bool, kept: "EvalRecord | None") -> "EvalRecord | None":
    """The evaluation whose state a save writes; None: the current agent."""
    return kept if keeps_best else None


def describe(saved: "EvalRecord | None", best: "EvalRecord | None") -> str:
    """``current agent``, or ``best eval (500 at 17,500)``: mean greedy return at env steps."""
    if saved is None:
        return "current agent"
    # The kept one is not the best when a better evaluation ran while keep-best was off.
    what = "best eval" if saved == best else "kept eval"
    return f"{what} ({fmt(saved.mean)} at {saved.steps:,})"


# --- commands: these touch the session, so they run where it trains only ---------------------
def save_agent(session: "Session", path: str) -> str:
    """Save what the status bar says ``s`` saves; returns the note saying what was saved."""
    evals = session.evaluations
    saved = saved_eval(evals.plan.keep_best, evals.kept)
    session.save(path, best=saved is not None)
    return f"Saved the {describe(saved, evals.best)} to {path}"


def set_keep_best(session: "Session", on: bool) -> str:
    """Turn keep-best on or off (evaluating by default where the scene does not); returns a note."""
    plan = session.evaluations.plan
    every = (plan.every or default_eval_every(session.scene)) if on else plan.every
    session.set_eval_plan(dataclasses.replace(plan, keep_best=on, every=every))
    session.publish()
    if not on:
        return "Keep best off: s saves the current agent"
    note = "Keep best on: s saves the best evaluation's agent"
    return note + (f" (evaluating every {every:,} steps)" if not plan.every else "")
