"""The errors rlplay shows to people: one line, naming the file, the field and what was expected."""

from __future__ import annotations


class RlplayError(Exception):
    """An error caused by user input; the CLI prints it as one line and exits with status 2."""


class SceneError(RlplayError):
    """A scene file that cannot be used: ``FILE: FIELD: what was expected``.

    ``cells``: the map cells (row, column from 0) the problem is about, for the editor to mark.
    """

    def __init__(self, source: str, field: str | None, message: str,
                 cells: tuple[tuple[int, int], ...] = ()) -> None:
        self.source, self.field, self.message, self.cells = source, field, message, cells
        where = f"{source}: {field}" if field else source
        super().__init__(f"{where}: {message}")


class HyperparameterError(RlplayError):
    """A hyperparameter value that is out of range or of the wrong type."""

    def __init__(self, name: str, message: str) -> None:
        self.name, self.message = name, message
        super().__init__(f"{name}: {message}")


class AgentFileError(RlplayError):
    """A saved-agent file that is corrupt, foreign or does not fit."""


class DivergenceError(RlplayError):
    """Training produced NaN or inf; names the step so the run can be understood."""
