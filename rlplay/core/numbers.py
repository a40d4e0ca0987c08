"""How a number is written for a person: one rule for the panels, the notes and the reports."""

from __future__ import annotations


def fmt(x: float | None, width: int = 0) -> str:
    """A number, short: 3 significant figures for small values, none wasted for large ones."""
    if x is None:
        return "–".rjust(width)
    if abs(x) >= 1000 or x == int(x) and abs(x) >= 10:
        text = f"{x:.0f}"
    elif abs(x) >= 100:
        text = f"{x:.1f}"
    else:
        text = f"{x:.3g}" if abs(x) < 1e-3 and x != 0 else f"{x:.2f}"
    return text.rjust(width)
