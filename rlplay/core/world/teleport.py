"""Teleport cells (Sutton & Barto, Example 3.5's A and B): reading and checking their targets.

A teleport cell is a state like any other, entered as floor is; every action taken in it lands on
its ``target`` cell and pays the cell's reward. Targets are written [row, column], counted from 1
as every message counts; they are kept 0-based. ``r`` is the scene reader (``reader.FieldReader``).
"""

from __future__ import annotations

from typing import Any, Mapping

TELEPORT = "teleport"


def read_target(r: Any, entry: dict, where: str) -> tuple[int, int] | None:
    """A teleport cell's target, [row, column] counted from 1 as the messages count; kept 0-based."""
    teleport = entry.get("on_enter") == TELEPORT
    if "target" not in entry:
        if teleport:
            r.fail(where + ".target", "missing; a teleport cell needs the cell it sends to, as [row, column]")
        return None
    if not teleport:
        r.fail(where + ".target", f'only for on_enter = "{TELEPORT}"')
    value = entry["target"]
    if not (isinstance(value, list) and len(value) == 2 and all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
        r.fail(where + ".target", f"expected [row, column], two whole numbers counted from 1, got {value!r}")
    return value[0] - 1, value[1] - 1


def check_targets(r: Any, rows: tuple[str, ...], legend: Mapping[str, Any]) -> None:
    """Every teleport target used on the map is a cell of the map one can stand on."""
    for char, cell in legend.items():
        if cell.target is None or not any(char in row for row in rows):
            continue
        i, j = cell.target
        where = f"env.legend.{char}.target"
        if not (0 <= i < len(rows) and 0 <= j < len(rows[0])):
            r.fail(where, f"[{i + 1}, {j + 1}] is off the map; expected a row in 1-{len(rows)} and a column in 1-{len(rows[0])}")
        there = legend[rows[i][j]]
        if there.kind == "wall" or there.on_enter != "none":
            r.fail(where, f"[{i + 1}, {j + 1}] is a {there.kind} cell ({there.on_enter}); expected a cell one can stand on",
                   ((i, j),))
