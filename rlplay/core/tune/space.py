"""What a study searches: each setting's range or choices, from ``--param`` or from ``hp()`` metadata.

``--param lr=1e-5:1e-2:log``, ``--param alpha=0.05:1``, ``--param loss=huber,mse``,
``--param batch_size=32,64,128``. Without ``--param``, every setting whose ``hp()`` has a
``search`` range (learning rates, α, ε: their ``log`` flag too); an algorithm that marks none
(a user's own) is searched over its live numbers that have both bounds. Every value a trial
draws is checked by the setting's own ``ParamSpec`` before it runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rlplay.core.errors import HyperparameterError, RlplayError
from rlplay.core.params import ParamSpec, parse_assignment, specs


@dataclass(frozen=True)
class Dimension:
    """One searched setting: a range (``low``..``high``, ``log``, whole numbers for ints) or choices."""

    name: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    integer: bool = False
    choices: tuple[Any, ...] | None = None

    def suggest(self, trial: Any) -> Any:
        if self.choices is not None:
            return trial.suggest_categorical(self.name, list(self.choices))
        if self.integer:
            return trial.suggest_int(self.name, int(self.low), int(self.high), log=self.log)
        return trial.suggest_float(self.name, self.low, self.high, log=self.log)

    def describe(self) -> str:
        if self.choices is not None:
            return f"{self.name} in {{{', '.join(map(str, self.choices))}}}"
        return f"{self.name} in [{self.low:g}, {self.high:g}]" + (" (log)" if self.log else "")

    def to_json(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if v not in (None, False)}


def parse_param(text: str, known: dict[str, ParamSpec], algo: str) -> Dimension:
    """``NAME=LOW:HIGH[:log]`` or ``NAME=A,B,C``; RlplayError naming the flag otherwise."""
    flag = f"--param {text}"
    name, value = parse_assignment(text, where=flag, example="--param lr=1e-5:1e-2:log")
    if name not in known:
        raise RlplayError(f"{flag}: {algo} has no setting {name!r}; expected one of {', '.join(known)}")
    spec = known[name]
    try:
        if ":" in value:
            parts = value.split(":")
            log = len(parts) == 3 and parts[2].strip() == "log"
            if len(parts) not in (2, 3) or (len(parts) == 3 and not log) or spec.choices or spec.type is bool:
                raise ValueError
            low, high = (spec.coerce(name, part) for part in parts[:2])
            if not low < high or (log and low <= 0):
                raise ValueError
            return Dimension(name, low, high, log=log, integer=spec.type is int)
        choices = tuple(spec.coerce(name, item.strip()) for item in value.split(","))
        if len(set(choices)) != len(choices):
            raise ValueError
        return Dimension(name, choices=choices)
    except HyperparameterError as exc:
        raise RlplayError(f"{flag}: {exc.message}") from None
    except ValueError:
        raise RlplayError(f"{flag}: expected NAME=LOW:HIGH with LOW < HIGH (LOW > 0 with :log), "
                          "or NAME=A,B,C, e.g. lr=1e-5:1e-2:log") from None


def default_space(known: dict[str, ParamSpec]) -> list[Dimension]:
    """The settings ``hp()`` marks for searching, or every live bounded number where none is marked."""
    marked = [Dimension(name, *spec.search, log=spec.log, integer=spec.type is int)
              for name, spec in known.items() if spec.search is not None]
    if marked:
        return marked
    return [Dimension(name, spec.low, spec.high, log=spec.log, integer=spec.type is int)
            for name, spec in known.items()
            if spec.live and spec.type in (int, float) and spec.low is not None and spec.high is not None
            and not spec.choices]


def search_space(config_cls: type, params: list[str], algo: str) -> list[Dimension]:
    known = specs(config_cls)
    space = [parse_param(text, known, algo) for text in params] if params else default_space(known)
    names = [d.name for d in space]
    for name in names:
        if names.count(name) > 1:
            raise RlplayError(f"--param: {name} appears twice")
    if not space:
        raise RlplayError(f"--param: {algo} has no setting to search by default; add --param NAME=LOW:HIGH")
    return space
