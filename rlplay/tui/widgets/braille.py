"""A braille canvas: each terminal cell holds 2 × 4 dots, so lines at any angle look smooth.

Dots are about square (a cell is twice as tall as it is wide), so a line drawn from an angle needs
no aspect correction. Each cell keeps the style of the last line that put a dot in it.
"""

from __future__ import annotations

import math

BLANK = 0x2800
BITS = ((0x01, 0x08), (0x02, 0x10), (0x04, 0x20), (0x40, 0x80))  # [dot row][dot column]


class Braille:
    def __init__(self, width: int, height: int) -> None:
        self.width, self.height = width, height  # in cells
        self.bits = [[0] * width for _ in range(height)]
        self.styles: list[list[str]] = [[""] * width for _ in range(height)]

    def dot(self, x: int, y: int, style: str = "") -> None:
        """Set the dot at (x, y), counted in dots from the top left."""
        if 0 <= x < 2 * self.width and 0 <= y < 4 * self.height:
            row, col = y // 4, x // 2
            self.bits[row][col] |= BITS[y % 4][x % 2]
            self.styles[row][col] = style

    def line(self, x0: float, y0: float, x1: float, y1: float, style: str = "", every: int = 1) -> None:
        """A line of dots from (x0, y0) to (x1, y1); ``every`` > 1 draws a dotted one."""
        n = max(1, math.ceil(max(abs(x1 - x0), abs(y1 - y0))))
        for i in range(0, n + 1, every):
            self.dot(round(x0 + (x1 - x0) * i / n), round(y0 + (y1 - y0) * i / n), style)

    def ray(self, x: float, y: float, angle: float, length: float, style: str = "", every: int = 1) -> None:
        """A line from (x, y) of ``length`` dots at ``angle`` radians from straight up (positive: right)."""
        self.line(x, y, x + length * math.sin(angle), y - length * math.cos(angle), style, every)

    def cell(self, row: int, col: int) -> str | None:
        """The cell's character, or None if no dot is set in it."""
        bits = self.bits[row][col]
        return chr(BLANK + bits) if bits else None
