"""Linear features of one discrete state s of n, as a table (row s: x(s)): section 9.5.

* ``aggregation``: ``groups`` equal groups of neighbouring states, one feature on per group;
* ``polynomial``: 1, x, x², …, x^order with x = (s + 1)/n in (0, 1];
* ``fourier``: cos(iπx), i = 0 … order (the one-dimensional Fourier cosine basis).
"""

from __future__ import annotations

import numpy as np

KINDS = ("aggregation", "polynomial", "fourier")


def feature_table(kind: str, n_states: int, groups: int = 10, order: int = 5) -> np.ndarray:
    s = np.arange(n_states)
    if kind == "aggregation":
        table = np.zeros((n_states, groups))
        table[s, s * groups // n_states] = 1.0
        return table
    x = (s + 1) / n_states
    powers = np.arange(order + 1)
    if kind == "polynomial":
        return x[:, None] ** powers[None, :]
    if kind == "fourier":
        return np.cos(np.pi * x[:, None] * powers[None, :])
    raise ValueError(f"unknown features {kind!r}; expected one of {', '.join(KINDS)}")
