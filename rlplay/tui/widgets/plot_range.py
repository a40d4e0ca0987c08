"""The reward plot's y range: all of its data (and reference lines) with a margin on both sides.

plotext's own range hugs the data, so a flat run of equal returns sits on the frame's edge, and
a reference line outside the data is not drawn at all.
"""

from __future__ import annotations

import math
from typing import Iterable

MARGIN = 0.08  # of the data's span, above and below


def padded_range(values: Iterable[float], rows: int = 10, margin: float = MARGIN) -> tuple[float, float] | None:
    """(low, high) covering every finite value with a margin of at least one of the plot's
    ``rows`` above and below (a line in the margin row still touches the frame); None if no value."""
    finite = [float(v) for v in values if v is not None and math.isfinite(v)]
    if not finite:
        return None
    low, high = min(finite), max(finite)
    span = high - low
    # Equal values: a span from their size (or 1 around 0); the line sits in the middle.
    if span == 0:
        span = abs(high) * 2 * margin or 1.0
    pad = span * max(margin, 1.0 / (rows - 2) if rows > 3 else 0.0)  # too few rows: the plain margin
    return low - pad, high + pad


def episode_ticks(first: float, last: float, width: int) -> tuple[list[float], list[str]]:
    """Whole-number ticks from episode ``first`` to ``last`` and their labels, one per ~12 columns
    of ``width`` at most: 1, 2 or 5 times a power of ten apart, never two on one number."""
    low, high = math.ceil(first), math.floor(last)
    if high <= low:
        return [float(low)], [f"{low:,}"]
    wanted = max(2, min(6, width // 12))
    step = next(m * 10**k for k in range(16) for m in (1, 2, 5) if high // (m * 10**k) - -(-low // (m * 10**k)) < wanted)
    ticks = list(range(-(-low // step) * step, high + 1, step))
    if len(ticks) < 2:
        ticks = [low, high]
    return [float(t) for t in ticks], [f"{t:,}" for t in ticks]
