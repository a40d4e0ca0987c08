"""Reading a scene's TOML: typed access that names the field in every error."""

from __future__ import annotations

from typing import Any

from rlplay.core.errors import SceneError


class FieldReader:
    """Typed access to a parsed TOML document, raising SceneError with the field's dotted name."""

    _NAMES = {str: "text", int: "an integer", float: "a number", bool: "true or false", dict: "a table", list: "a list"}

    def __init__(self, source: str, data: dict) -> None:
        self.source, self.data = source, data

    def fail(self, where: str, message: str, cells: tuple[tuple[int, int], ...] = ()) -> None:
        raise SceneError(self.source, where, message, cells)

    def keys(self, prefix: str, table: dict, allowed: tuple[str, ...]) -> None:
        for key in table:
            if key not in allowed:
                self.fail(prefix + key, "unknown key; expected one of " + ", ".join(allowed))

    _MISSING = object()

    def get(self, table: dict, key: str, kind: type, prefix: str = "", default: Any = _MISSING,
            low: float | None = None, high: float | None = None, choices: tuple[str, ...] | None = None) -> Any:
        where = prefix + key
        if key not in table:
            if default is self._MISSING:
                self.fail(where, f"missing; expected {self._NAMES[kind]}")
            return default
        value = table[key]
        ok = isinstance(value, kind) and not (kind in (int, float) and isinstance(value, bool))
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value, ok = float(value), True
        if not ok:
            self.fail(where, f"expected {self._NAMES[kind]}, got {value!r}")
        if choices is not None and value not in choices:
            self.fail(where, f"expected one of {', '.join(choices)}, got {value!r}")
        if (low is not None and value < low) or (high is not None and value > high):
            bounds = f"in [{low}, {high}]" if low is not None and high is not None else f">= {low}" if low is not None else f"<= {high}"
            self.fail(where, f"expected {self._NAMES[kind]} {bounds}, got {value!r}")
        return value
