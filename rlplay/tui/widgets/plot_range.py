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
