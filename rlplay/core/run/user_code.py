"""When the agent's own code raises, and when its file changes: the session goes on.

An exception in ``act``, ``learn``, ``end_episode`` or ``view`` stops the run with
:class:`AgentRaised` (the call, the transition it was handling, the traceback with the user's
own frame first) and the session remembers the step (:class:`Failure`): the next ``step`` or
``run`` does that step again (:func:`retry`) instead of a new one, so after a fix nothing is
skipped or done twice. :func:`reload_agent` swaps in the class as its file is now, keeping the
learned state when it still loads.
"""

from __future__ import annotations

import os
import traceback
from typing import TYPE_CHECKING, Any, NamedTuple

from rlplay.core.agents.base import Transition, Update

if TYPE_CHECKING:
    from rlplay.core.run.metrics import EpisodeRecord
    from rlplay.core.run.session import Session
    from rlplay.core.run.snapshot import StepResult

RLPLAY = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


class Failure(NamedTuple):
    """The step the agent's code raised in: which call, and what the step had got to."""

    call: str  # "act", "learn", "end_episode" or "view"
    transition: Transition | None
    update: Update | None
    record: "EpisodeRecord | None"


class AgentRaised(Exception):
    """The agent's code raised ``error`` in ``call`` while handling ``transition``."""

    def __init__(self, call: str, error: Exception, transition: Transition | None) -> None:
        self.call, self.error, self.transition = call, error, transition
        self.lines = user_first(error)
        super().__init__(f"{call}() raised {type(error).__name__}: {error}" + (f" at {self.lines[0]}" if self.lines else ""))

    def __reduce__(self) -> tuple:  # to the UI from a worker process: the user's exception by its name and text
        return _arrived, (self.call, type(self.error).__name__, str(self.error), self.transition, self.lines, str(self))


def _arrived(call: str, name: str, text: str, transition: Transition | None, lines: list[str], message: str) -> AgentRaised:
    raised = AgentRaised.__new__(AgentRaised)
    Exception.__init__(raised, message)
    raised.call, raised.error, raised.transition, raised.lines = call, type(name, (Exception,), {})(text), transition, lines
    return raised


def user_first(error: BaseException) -> list[str]:
    """The traceback as lines, the deepest frame outside rlplay (the user's file and line) first."""
    frames = traceback.extract_tb(error.__traceback__)
    own = [f for f in frames if not os.path.abspath(f.filename).startswith(RLPLAY + os.sep)]
    first = own[-1] if own else (frames[-1] if frames else None)
    lines = [f"{first.filename}:{first.lineno} in {first.name}: {(first.line or '').strip()}"] if first else []
    return lines + [line.rstrip("\n") for line in traceback.format_exception(error)]


def raised(session: "Session", call: str | None, exc: Exception, t: Transition | None = None,
           update: Update | None = None, record: "EpisodeRecord | None" = None) -> Exception:
    """The agent's code raised in ``call``: the session remembers the step to retry; the error to raise."""
    from rlplay.core.errors import RlplayError

    if call is None or isinstance(exc, RlplayError):  # not the agent's, or rlplay's own (a divergence)
        return exc
    session.failed = Failure(call, t, update, record)
    return AgentRaised(call, exc, t)


def retry(session: "Session") -> "StepResult | None":
    """Do again the step the agent's code raised in; None where there is nothing to redo (act, view)."""
    from rlplay.core.run.snapshot import StepResult

    failed, session.failed = session.failed, None
    if failed is None or failed.call in ("act", "view"):
        return None  # nothing happened yet: the next step is a fresh one
    t = failed.transition
    assert t is not None
    if failed.call == "learn":
        try:
            update = session.agent.learn(t)
        except Exception as exc:
            raise raised(session, "learn", exc, t) from None
        return session._learned(t, update)
    try:  # end_episode: the step and its episode's record are done
        session.agent.end_episode()
    except Exception as exc:
        raise raised(session, "end_episode", exc, t, failed.update, failed.record) from None
    session._start_episode()
    return StepResult(t, failed.update or Update("episode"), failed.record)


def reload_agent(session: "Session") -> str:
    """The agent's class as its file is now, with the learned state if it still loads; a note.

    RlplayError (one line) if the file does not load: the old agent stays.
    """
    from rlplay.core.agents import ALGORITHMS, loading
    from rlplay.core.params import build_config, specs

    cls = loading.load(session.algo, ALGORITHMS, fresh=True)
    params = {k: v for k, v in session.params.items() if k in specs(cls.Config)}
    live = {k: v for k, v in session.agent.hyperparameters().items() if k in params}
    agent = cls(session.world, build_config(cls.Config, {**params, **live}), seed=session.agent_seed)
    note = "Reloaded: learned state kept"
    try:
        agent.load_state_dict(session.agent.state_dict())
    except Exception as exc:
        note = f"Reloaded: the agent was reset (its learned state does not load: {_one_line(exc)})"
    session.agent, session.params = agent, params
    session.publish()
    return note


def _one_line(exc: Any) -> str:
    return " ".join(f"{type(exc).__name__}: {exc}".split())
