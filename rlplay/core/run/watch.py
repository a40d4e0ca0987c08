"""Which states the panels show, as data: the session copies only those while training.

A plain object, not a closure, so the UI can hand it to a worker process (it pickles).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


def window(centre: int, shown: int, size: int) -> int:
    """The first of ``shown`` rows (or columns) out of ``size``, centred on ``centre`` where it can be."""
    return min(max(centre - shown // 2, 0), max(size - shown, 0))


@dataclass(frozen=True)
class GridWindow:
    """obs -> the cells of a ``shown`` (rows, columns) window of an ``nrows`` × ``ncols`` grid, around the agent."""

    shown: tuple[int, int]
    nrows: int
    ncols: int

    def __call__(self, obs: Any) -> np.ndarray:
        r, c = divmod(int(obs), self.ncols)
        top, left = window(r, self.shown[0], self.nrows), window(c, self.shown[1], self.ncols)
        rows = np.arange(top, top + self.shown[0])[:, None] * self.ncols
        return (rows + np.arange(left, left + self.shown[1])[None, :]).ravel()


@dataclass(frozen=True)
class Watched:
    """obs -> the table's ``rows`` rows either side of the current state (it keeps that one centred),
    the grid's window (``around``; None: no grid drawn) and states always shown (``always``: a map of
    fixed states, Blackjack's)."""

    rows: int
    n_states: int
    around: GridWindow | None = None
    always: tuple[int, ...] = ()

    def __call__(self, obs: Any) -> np.ndarray:
        near = np.arange(max(int(obs) - self.rows, 0), min(int(obs) + self.rows + 1, self.n_states))
        parts = [near, np.asarray(self.always, dtype=near.dtype)]
        return np.concatenate(parts if self.around is None else [self.around(obs), *parts])
