"""How fast the playground trains: the speeds `+` and `-` step through, and the pace it starts at.

Flat out, a small grid world is solved before the eye can follow one episode. So unless told
otherwise (``rlplay play --speed``), the playground starts at a pace a person can follow: on a
grid world two and a half steps a second per cell (the nearest speed of the ladder), so that its
first (wandering) episodes take a few seconds whatever its size (benchmarks/first_episodes.py),
and CartPole at its own pace, 50 steps a second (one step is 0.02 s of its physics). Worlds that nobody could follow at their pace, or that take thousands of
episodes (Blackjack, Mountain Car), start flat out.
"""

from __future__ import annotations

import math
from typing import Any

SPEEDS: tuple[float | None, ...] = (2, 5, 12, 30, 50, 100, 300, 1000, 10_000, None)  # steps/s; None: flat out
STEPS_PER_CELL = 2.5  # a grid world's pace, per cell: its first episodes last a few seconds
WATCHABLE = 1000  # faster than this nobody follows the agent: flat out instead
CARTPOLE_PACE = 50  # steps/s: CartPole's own time step is 0.02 s


def starting_speed(args: Any, scene: Any) -> float | None:
    """``rlplay play``'s speed: ``--speed`` if given (a number, or None for max), else the scene's pace."""
    return args.speed if hasattr(args, "speed") else default_speed(scene)


def default_speed(scene: Any) -> float | None:
    """The speed training starts at on ``scene`` (steps/s, one of SPEEDS; None: flat out)."""
    if scene.is_grid:
        nrows, ncols = scene.env.shape
        return nearest_speed(STEPS_PER_CELL * nrows * ncols)
    if scene.env.id.startswith("CartPole"):
        return CARTPOLE_PACE
    return None


def nearest_speed(rate: float) -> float | None:
    """The speed of SPEEDS nearest to ``rate`` (by ratio); flat out above WATCHABLE."""
    if rate > WATCHABLE:
        return None
    return min((s for s in SPEEDS if s is not None), key=lambda s: abs(math.log(s / rate)))
