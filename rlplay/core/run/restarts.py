"""A stalled run starts over from fresh weights: the agent's ``restart_after`` setting.

DQN's greedy policy can collapse and not come back within the budget (a seed whose best greedy
mean is 241 at 12,288 steps and never better). With ``restart_after = N`` the run starts over,
in place, once N evaluations in a row have not beaten the best of this attempt, until an
evaluation reaches the solved level. The best state kept so far (keep-best) survives a restart,
so a restart can only add chances. The fresh weights are seeded from the agent's own seeded
stream: the same run restarts at the same step, with the same weights, every time.

A restart is an event: a ``{"event": "restart", ...}`` line in the metrics, a marker on the
reward plot, and a count in the run's summary.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rlplay.core.run.evaluation import EvalRecord
    from rlplay.core.run.session import Session


@dataclass(frozen=True, slots=True)
class RestartRecord:
    """One restart: after which evaluation, and where the run stood."""

    index: int  # 1-based
    steps: int
    episodes: int
    after_eval: int  # the evaluation that found the stall
    attempt_best: float  # the best mean of the attempt that stalled

    def to_json(self) -> dict:
        # No "eval" key: readers of --metrics tell an evaluation line by it.
        return {"event": "restart", "restart": self.index, "steps": self.steps, "episodes": self.episodes,
                "after_eval": self.after_eval, "attempt_best_mean_return": self.attempt_best}


def stalled(records: list[EvalRecord], patience: int) -> bool:
    """True when the last ``patience`` of an attempt's evaluations are all below its earlier best."""
    if len(records) <= patience:
        return False
    before = max(r.mean for r in records[:-patience])
    return all(r.mean <= before for r in records[-patience:])


def restart_if_stalled(session: Session, record: EvalRecord) -> RestartRecord | None:
    """After evaluation ``record``: restart the agent if its setting says the attempt has stalled."""
    patience = getattr(session.agent.config, "restart_after", 0)
    evals = session.evaluations
    if not patience or evals.solved_at_steps is not None or not hasattr(session.agent, "restart"):
        return None
    since = evals.restarts[-1].after_eval if evals.restarts else 0
    if not stalled([r for r in evals.records if r.index > since], patience):
        return None
    attempt = [r.mean for r in evals.records if r.index > since]
    restart = RestartRecord(len(evals.restarts) + 1, session.total_steps, session.stats.episodes, record.index, max(attempt))
    session.agent.restart(int(session.agent.rng.integers(2**31)))
    evals.restarts.append(restart)
    session.stats.markers.append((session.stats.episodes, "restart"))
    return restart
