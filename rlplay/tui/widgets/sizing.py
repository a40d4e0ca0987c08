"""How big a world's cells are drawn: as big as its panel allows, up to a readable maximum.

A terminal character is about twice as tall as it is wide, so a cell ``w`` characters wide is
``w // 2`` lines high to look square. Only a panel with a height limit (the playground's world
panel, the editor's map: ``max-height``) grows its cells; elsewhere (a race's small worlds, a
recording) cells keep the compact look: at most 3 characters, one line.
"""

from __future__ import annotations

from typing import Any

MAX_CELL_WIDTH = 15  # wider cells would only spread the same few characters further apart
COMPACT_WIDTH = 3  # in a panel of no fixed height
NUMBER_WIDTH = 7  # a cell with its value written on it: "-14.00" and a space
ASPECT = 2  # lines of a cell = its width // ASPECT
GROW_SHARE = 0.5  # the playground's cells grow taller only while the world takes at most half its column: the plot keeps its room


def cell_size(nrows: int, ncols: int, width: int, height: int | None, numbers: bool = False) -> tuple[int, int]:
    """(characters, lines) of each cell of an ``nrows`` × ``ncols`` world in ``width`` × ``height``
    of room (``height`` None: no limit, the compact look). ``numbers``: room wanted for a value
    written over the cell's arrows, two lines (kept when the width allows it, even if rows are cut)."""
    across = max(width // max(ncols, 1), 1)
    if height is None:
        if numbers and across >= NUMBER_WIDTH:
            return NUMBER_WIDTH, 2
        return min(across, COMPACT_WIDTH), 1
    w = min(across, MAX_CELL_WIDTH)
    lines = min(max(height // max(nrows, 1), 1), max(w // ASPECT, 1))
    if numbers and w >= NUMBER_WIDTH:
        lines = max(lines, 2)
    return w, lines


def panel_room(widget: Any, share: float = 1.0) -> tuple[int, int | None]:
    """(columns, lines) a widget may fill in its panel: the panel's width, and the lines its
    ``max-height`` leaves, or ``share`` of its column if less (None: the panel has no height
    limit, or is not laid out yet)."""
    panel = widget.parent
    if panel is None:
        return 80, None
    width = panel.size.width  # 0 before layout: a panel as wide as its world (auto) keeps one character a cell
    limit, outer = panel.styles.max_height, panel.parent
    if limit is None or outer is None or not outer.size.height:
        return width, None
    lines = min(int(limit.resolve(outer.size, widget.app.size)), int(outer.size.height * share))
    return width, lines - panel.styles.gutter.height
