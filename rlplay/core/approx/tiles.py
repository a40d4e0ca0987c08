"""Sutton's hashing tile coder (tiles3): an index hash table (IHT) and asymmetrically offset tilings.

Each float is scaled so that one unit is one tile's width. Tiling t of n is offset by t·(1, 3, 5, …)/n
of a tile in dimensions 1, 2, 3, … (the asymmetric offsets of section 9.5.4); a tile's coordinates
are (t, its cell in every dimension, the ints), and the IHT numbers coordinates in order of first
sight, so the features of a state are its n table indices. Once the table is full, coordinates
share indices by hash (collisions), as in tiles3.

``TileCoder`` scales a bounded observation so that each dimension's range spans ``tiles`` tiles
(the book: 8 tilings of 8 × 8 tiles over position × velocity; 4096 table entries).
"""

from __future__ import annotations

from math import floor
from typing import Sequence


class IHT:
    """Index hash table: coordinates → 0, 1, 2, … in order of first sight, at most ``size`` of them."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.overfull = 0  # lookups that found the table full and hashed instead
        self.dictionary: dict[tuple, int] = {}

    def count(self) -> int:
        return len(self.dictionary)

    def index(self, coords: tuple, readonly: bool = False) -> int | None:
        d = self.dictionary
        found = d.get(coords)
        if found is not None or readonly:
            return found
        if len(d) >= self.size:
            self.overfull += 1
            return hash(coords) % self.size
        d[coords] = len(d)
        return d[coords]

    @classmethod
    def from_keys(cls, size: int, keys: Sequence[Sequence[int]], overfull: int = 0) -> "IHT":
        """A table holding ``keys`` in this order (what a saved agent keeps)."""
        table = cls(size)
        table.overfull = overfull
        table.dictionary = {tuple(k): i for i, k in enumerate(keys)}
        return table


def tile_coords(numtilings: int, floats: Sequence[float]) -> list[list[int]]:
    """Per tiling, [t, cell in dimension 1, cell in dimension 2, …] (without the ints)."""
    qfloats = [floor(f * numtilings) for f in floats]
    out = []
    for tiling in range(numtilings):
        coords, b = [tiling], tiling
        for q in qfloats:
            coords.append((q + b) // numtilings)
            b += 2 * tiling
        out.append(coords)
    return out


def tiles(iht: IHT, numtilings: int, floats: Sequence[float], ints: Sequence[int] = (), readonly: bool = False) -> list[int | None]:
    """tiles3's ``tiles``: the ``numtilings`` indices of the tiles holding ``floats`` (and ``ints``)."""
    extra = list(ints)
    return [iht.index(tuple(c + extra), readonly) for c in tile_coords(numtilings, floats)]


class TileCoder:
    """Tiles over a bounded box, one set per action (the action is tiles3's int)."""

    def __init__(self, low: Sequence[float], high: Sequence[float], tilings: int = 8, tiles_per_dim: int = 8,
                 size: int = 4096) -> None:
        # As in the book's code, x · tiles/(high − low), not shifted by low: the same tiles as tiles3's users get.
        self.scale = [tiles_per_dim / (float(h) - float(lo)) for lo, h in zip(low, high)]
        self.tilings = tilings
        self.iht = IHT(size)

    def scaled(self, obs: Sequence[float]) -> list[float]:
        return [float(x) * s for x, s in zip(obs, self.scale)]

    def active(self, obs: Sequence[float], actions: Sequence[int], readonly: bool = False) -> list[list[int | None]]:
        """For each action, the indices of its active tiles at ``obs`` (one tiling pass for all)."""
        # The inner loop of every tile-coded agent: tuples joined (not lists made and turned into tuples).
        cells = [tuple(c) for c in tile_coords(self.tilings, self.scaled(obs))]
        iht = self.iht
        get, index = iht.dictionary.get, iht.index
        out = []
        for a in actions:
            tail = (a,)
            keys = [c + tail for c in cells]
            found = [*map(get, keys)]
            if None in found and not readonly:
                found = [index(k) for k in keys]
            out.append(found)
        return out
