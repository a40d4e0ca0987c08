"""The race table: a row per contestant, as text the playground and ``rlplay race --headless`` both show."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from rlplay.core.numbers import fixed


@dataclass(frozen=True)
class Row:
    """A contestant's line in the race table."""

    name: str
    seeds: int
    episodes: tuple[int, int]  # fewest and most over seeds
    recent: float | None  # last-100 mean return, mean over seeds
    recent_range: tuple[float, float] | None
    greedy: float | None  # final greedy evaluation (or the latest one), mean over seeds
    solved: int  # seeds whose evaluation reached the solved level
    solved_at: float | None  # median env steps to that, over the seeds that did
    done: int
    errors: tuple[str, ...] = ()
    loops: int = 0  # seeds whose final greedy policy walks in a circle to the step cap


TABLE_HEADER = ("contestant", "seeds", "episodes", "return (last 100)", "seed range", "greedy eval", "solved at")
SHORT_HEADER = ("contestant", "seeds", "episodes", "return", "range", "greedy", "solved at")  # where the long ones do not fit


def cells(row: Row) -> tuple[str, ...]:
    """A table row as text: the playground and ``rlplay race --headless`` show the same."""
    low, high = row.episodes
    episodes = f"{low:,}" if low == high else f"{low:,}–{high:,}"
    spread = "–" if row.recent_range is None else f"{fixed(row.recent_range[0])} … {fixed(row.recent_range[1])}"
    solved = "–" if not row.solved else f"{row.solved_at:,.0f} steps ({row.solved}/{row.seeds})"
    name = row.name + (f" ({len(row.errors)} failed)" if row.errors else "")
    greedy = fixed(row.greedy) + (f" ({row.loops} of {row.seeds} seeds loop)" if row.loops else "")
    return (name, str(row.seeds), episodes, fixed(row.recent), spread, greedy, solved)


def table_text(rows: Sequence[Row], solved: float | None) -> str:
    """The race table as plain text (the playground draws the same columns)."""
    header = TABLE_HEADER
    lines = [header] + [cells(row) for row in rows]
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    text = ["  ".join(cell.ljust(w) if i == 0 else cell.rjust(w) for i, (cell, w) in enumerate(zip(line, widths)))
            for line in lines]
    if solved is not None:
        text.append(f"solved level {solved:g}; returns are mean over seeds, the range is the seeds' lowest and highest")
    return "\n".join(text)
