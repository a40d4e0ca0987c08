"""Numbers as the screens and tables show them: the one home of how a number is written for a reader.

A number that is zero but for float rounding reads as zero: a TD error of 0.1 + 0.2 - 0.3 is
-8.88e-16 here, and a screen that says so sends a newcomer looking for a bug.
"""

from __future__ import annotations

ZERO = 1e-12  # relative to the numbers a value came from: rounding leaves ~1e-16 of them


def clean(x: float, scale: float = 1.0) -> float:
    """``x``, or 0.0 where it is within ZERO of zero relative to ``scale`` (the size of the numbers
    it was computed from; 1 at least), -0.0 included."""
    return 0.0 if abs(x) <= ZERO * max(1.0, abs(scale)) else x


def fmt(x: float | None, width: int = 0, scale: float = 1.0) -> str:
    """A number, short: 3 significant figures for small values, none wasted for large ones;
    ``scale``: see :func:`clean`."""
    if x is None:
        return "–".rjust(width)
    x = clean(x, scale)
    if abs(x) >= 1000 or x == int(x) and abs(x) >= 10:
        text = f"{x:.0f}"
    elif abs(x) >= 100:
        text = f"{x:.1f}"
    else:
        text = f"{x:.2f}"
        if x != 0 and float(text) == 0:  # small but not zero: its figures, never a "-0.00"
            text = f"{x:.3g}"
    return text.rjust(width)


def sci(x: float | None) -> str:
    """Four significant figures, in e-notation where the number is very large or very small."""
    if x is None:
        return "–"
    x = clean(x)
    if x != 0 and (abs(x) >= 1e5 or abs(x) < 1e-3):
        return f"{x:.2e}"
    return f"{x:.4g}"


def fixed(x: float | None, digits: int = 1, none: str = "–") -> str:
    """``digits`` decimals; a value that rounds to zero reads 0.0, never -0.0."""
    if x is None:
        return none
    text = f"{x:.{digits}f}"
    return text.lstrip("-") if float(text) == 0 else text
