"""A race's contestants: each an algorithm with its settings, one ``rlplay train`` run per seed.

From ``rlplay race``'s flags (a sweep's configurations, :func:`contestants`) or from the
playground (its session against another algorithm, :func:`against`); every value is checked
as ``rlplay train`` checks it before any worker starts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

from rlplay.core.errors import RlplayError
from rlplay.core.params import parse_assignment, specs
from rlplay.core.run.session import Session
from rlplay.core.run.training import RunSpec
from rlplay.core.sweep.grid import SweepSpec, parse_seeds


@dataclass(frozen=True)
class Contestant:
    """One line on the plot: an algorithm with its settings, one run per seed."""

    name: str
    runs: tuple[RunSpec, ...]

    @property
    def algo(self) -> str:
        return self.runs[0].algo or self.runs[0].scene().algo

    @property
    def seeds(self) -> tuple[int, ...]:
        return tuple(int(run.seed) for run in self.runs if run.seed is not None)


def contestant_name(algo: str, settings: Sequence[tuple[str, str, Any]]) -> str:
    return " ".join([algo, *(f"{name}={value}" for name, _, value in settings)])


def contestants(spec: SweepSpec) -> list[Contestant]:
    """A sweep's configurations as contestants, every value checked as ``rlplay train`` checks it."""
    runs = spec.check()
    if len(spec.configurations()) < 2:
        raise RlplayError("--algos: a race needs two contestants or more, e.g. --algos sarsa,q-learning "
                          "or --set alpha=0.1,0.5")
    n = len(spec.seeds)
    return [Contestant(contestant_name(algo, settings), tuple(runs[i * n:(i + 1) * n]))
            for i, (algo, settings) in enumerate(spec.configurations())]


def race_seeds(text: str) -> tuple[int, ...]:
    """``--seeds``: a count (``10``: seeds 0 to 9), or seeds as a sweep takes them (``0-9``, ``3,5,8``)."""
    text = str(text).strip()
    if text.isdigit():
        if int(text) < 1:
            raise RlplayError(f"--seeds: expected a count >= 1 or seeds like 0-9 or 3,5,8, got {text!r}")
        return tuple(range(int(text)))
    return parse_seeds(text)


def against(session: Session, algo: str, settings: str, seeds: str) -> list[Contestant]:
    """The playground's race: the session's algorithm and settings (as they are now) against
    ``algo`` with the session's settings it shares, ``settings`` (``"alpha=0.1 epsilon=0.05"``) on top."""
    from rlplay.core import agents

    mine = tuple((name, f"--set {name}", value) for name, value in session.params.items())
    shared = {name: value for name, value in session.params.items() if name in specs(agents.agent_class(algo).Config)}
    typed = []
    for item in settings.replace(",", " ").split():
        name, value = parse_assignment(item, where=f"settings: {item!r}", example="alpha=0.1")
        typed.append((name, f"--set {item.partition('=')[0]}", value))
    theirs = {**{name: (name, f"--set {name}", value) for name, value in shared.items()},
              **{name: (name, flag, value) for name, flag, value in typed}}
    if algo == session.algo and all(str(session.params.get(n)) == str(v) for n, _, v in typed):
        raise RlplayError("a race needs a difference: choose another algorithm or change a setting")
    seed_list = race_seeds(seeds)
    base = RunSpec.from_scene(session.scene)
    out = []
    for name, algo_, settings_ in ((f"{session.algo} (yours)", session.algo, mine),
                                   (contestant_name(algo, typed), algo, tuple(theirs.values()))):
        runs = tuple(base.with_(algo=algo_, settings=settings_, seed=seed) for seed in seed_list)
        runs[0].check()  # a bad setting is refused here, with train's one-line message
        out.append(Contestant(name, runs))
    return out
