"""The colour scale for state values, shared by the grid view and its legend."""

from __future__ import annotations

import numpy as np
from rich.color import Color
from rich.style import Style

from rlplay.core.numbers import fmt  # noqa: F401 - the widgets' number format

# Low values red, middle dark, high values green: reads on dark and light themes alike.
_LOW = (150, 40, 40)
_MID = (45, 45, 60)
_HIGH = (40, 140, 70)


def _mix(a: tuple[int, int, int], b: tuple[int, int, int], t: float) -> Color:
    return Color.from_rgb(*(round(x + (y - x) * t) for x, y in zip(a, b)))


Scale = tuple[tuple[int, int, int], tuple[int, int, int], tuple[int, int, int]]
DEFAULT_SCALE: Scale = (_LOW, _MID, _HIGH)


def value_colour(value: float, low: float, high: float, scale: Scale = DEFAULT_SCALE) -> Color:
    """Colour of ``value`` on a scale from ``low`` (red) to ``high`` (green); ``scale``: the three
    colours (low, middle, high), the theme's where there is one."""
    bottom, mid, top = scale
    if high - low < 1e-12:
        return _mix(mid, mid, 0.0)
    t = min(max((value - low) / (high - low), 0.0), 1.0)
    return _mix(bottom, mid, t * 2) if t < 0.5 else _mix(mid, top, t * 2 - 1)


def value_colours(values: np.ndarray, low: float, high: float, scale: Scale = DEFAULT_SCALE) -> np.ndarray:
    """:func:`value_colour` of many values at once, as integer (r, g, b) triplets (…, 3)."""
    bottom, mid, top = scale
    if high - low < 1e-12:
        return np.broadcast_to(np.array(mid), (*np.shape(values), 3))
    t = np.clip((np.nan_to_num(np.asarray(values, dtype=np.float64), nan=low) - low) / (high - low), 0.0, 1.0)[..., None]
    lower = t < 0.5
    a = np.where(lower, np.array(bottom, dtype=np.float64), np.array(mid, dtype=np.float64))
    b = np.where(lower, np.array(mid, dtype=np.float64), np.array(top, dtype=np.float64))
    return np.round(a + (b - a) * np.where(lower, t * 2, t * 2 - 1)).astype(np.int64)


def scale_styles(low: float, high: float, n: int, scale: Scale = DEFAULT_SCALE) -> list[Style]:
    """``n`` background styles from low to high, for a legend bar."""
    return [Style(bgcolor=value_colour(low + (high - low) * i / max(n - 1, 1), low, high, scale)) for i in range(n)]
