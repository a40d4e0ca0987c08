"""A test-only oracle for the tile coder: tiles3's algorithm written out the plain way, one tiling
at a time, as its reference manual describes it (http://incompleteideas.net/tiles/tiles3.html).

For tiling t of n, with the floats already scaled to tile units: the float's grid coordinate is
floor((floor(f·n) + t·(1 + 2i)) / n) in dimension i (asymmetric offsets 1, 3, 5, …), and the
tile is named by (t, the coordinates, the ints). A table numbers names 0, 1, 2, … as they first
appear; once it holds ``size`` names, a new one gets hash(name) mod size.
"""

from __future__ import annotations

import math


class Table:
    def __init__(self, size: int) -> None:
        self.size, self.names = size, {}

    def number(self, name: tuple) -> int:
        if name not in self.names:
            if len(self.names) >= self.size:
                return hash(name) % self.size
            self.names[name] = len(self.names)
        return self.names[name]


def tile_numbers(table: Table, n: int, floats: list[float], ints: list[int]) -> list[int]:
    numbers = []
    for t in range(n):
        name = [t]
        for i, f in enumerate(floats):
            name.append(math.floor((math.floor(f * n) + t * (1 + 2 * i)) / n))
        numbers.append(table.number(tuple(name + list(ints))))
    return numbers
