"""The editor's map: a cursor to move with the arrows or the mouse, and cells to paint.

It draws a :class:`~rlplay.core.world.editing.SceneDraft` with the playground's glyphs and colours
and edits it on keys and clicks; after every change it posts :class:`MapEditor.Edited`, after a
move :class:`MapEditor.Moved`, and the screen redraws its panels.
"""

from __future__ import annotations

from typing import Any

from rich.style import Style
from rich.text import Text
from textual import events
from textual.binding import Binding
from textual.message import Message
from textual.widget import Widget

from rlplay.core.errors import RlplayError
from rlplay.core.world.editing import KIND_CHARS, SceneDraft
from rlplay.tui.keys import Key
from rlplay.tui.widgets.sizing import cell_size, panel_room
from rlplay.tui.widgets.grid_cells import FIXED, GLYPHS, PLAIN, WALL

CURSOR = Style(color="black", bgcolor="rgb(255,220,60)", bold=True)  # too narrow for [ ]: a yellow cell
PROBLEM = Style(color="white", bgcolor="rgb(200,30,30)", bold=True)
UNKNOWN = Style(color="white", bgcolor="rgb(120,0,120)", bold=True)
START = Style(color="rgb(255,220,60)", bgcolor="rgb(45,45,60)", bold=True)


def _paint(key: str, kind: str) -> Binding:
    return Binding(key, f"paint('{kind}')", f"paint {kind}", show=False)


class MapEditor(Widget, can_focus=True):
    """The map of a draft; ``marks`` are the cells the current problem is about."""

    DEFAULT_CSS = """
    MapEditor { width: auto; height: auto; }
    """

    BINDINGS = [
        Binding("up", "move(-1, 0)", "up", show=False),
        Binding("down", "move(1, 0)", "down", show=False),
        Binding("left", "move(0, -1)", "left", show=False),
        Binding("right", "move(0, 1)", "right", show=False),
        Binding("full_stop", "paint('floor')", "paint", key_display=". # S G H C"),
        _paint("number_sign", "wall"), _paint("s,S", "start"), _paint("g,G", "goal"),
        _paint("h,H", "hole"), _paint("c,C", "cliff"),
        Binding("space,enter", "paint_brush", "paint again", show=False),
        Binding("o", "on_enter", "what entering does", show=False),
        Key("plus,equals_sign", "resize('row', 1)", "add a row below", show=False,
            title="Add a row", help="Add a row at the cursor"),
        Key("minus", "resize('row', -1)", "remove the row", show=False,
            title="Remove a row", help="Remove a row at the cursor"),
        Key("greater_than_sign", "resize('column', 1)", "add a column right", show=False,
            title="Add a column", help="Add a column at the cursor"),
        Key("less_than_sign", "resize('column', -1)", "remove the column", show=False,
            title="Remove a column", help="Remove a column at the cursor"),
        Binding("right_square_bracket", "wind(1)", "more wind in this column", show=False),
        Binding("left_square_bracket", "wind(-1)", "less wind in this column", show=False),
        Key("u,ctrl+z", "undo", "undo", title="Undo", help="Undo the last change"),
        Key("y,ctrl+y", "redo", "redo", show=False, title="Redo", help="Redo what was undone"),
    ]

    class Edited(Message):
        """The draft changed."""

    class Moved(Message):
        """The cursor moved."""

    def __init__(self, draft: SceneDraft, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.draft = draft
        self.cursor = (0, 0)
        self.brush = "wall"
        self.marks: frozenset[tuple[int, int]] = frozenset()
        self._stroke = False

    # --- drawing ---------------------------------------------------------------------------
    def cell_shape(self) -> tuple[int, int]:
        width, height = panel_room(self)
        nrows, ncols = self.draft.shape
        return cell_size(nrows, ncols, width, None if height is None else height - bool(self._wind()))

    def get_content_width(self, container, viewport) -> int:
        return self.draft.shape[1] * self.cell_shape()[0]

    def get_content_height(self, container, viewport, width: int) -> int:
        return self.draft.shape[0] * self.cell_shape()[1] + bool(self._wind())

    def _wind(self) -> list[int]:
        """The wind under each column, if the map has one (of the right length to draw)."""
        wind = self.draft.value("wind")
        ok = isinstance(wind, list) and len(wind) == self.draft.shape[1] and all(isinstance(w, int) for w in wind)
        return wind if ok else []

    def render(self) -> Text:
        w, h = self.cell_shape()
        text = Text(no_wrap=True, overflow="crop")
        for i, row in enumerate(self.draft.rows):
            cells = [self._cell(i, j, char, w) for j, char in enumerate(row)]
            for line in range(h):
                if i or line:
                    text.append("\n")
                for middle, other, style in cells:  # the glyph on the middle line, as the playground draws it
                    text.append(middle if line == (h - 1) // 2 else other, style)
        wind = self._wind()
        if wind:  # as the playground draws it: the upward push under each column
            text.append("\n")
            for j, strength in enumerate(wind):
                mark = (str(strength) if strength else "·").center(w)[:w]
                text.append(mark, "bold" if j == self.cursor[1] else "dim")
        return text

    def _cell(self, i: int, j: int, char: str, w: int) -> tuple[str, str, Style]:
        """Cell (i, j) ``w`` wide: its middle line, its other lines and their style."""
        glyph, style = self._glyph(char)
        wall = char in self.draft.legend and self.draft.legend[char].kind == "wall"
        if (i, j) in self.marks:
            style = PROBLEM
        if (i, j) == self.cursor and w >= 3:  # brackets around the cell, on all its lines
            inside = w - 2
            fill = "█" * inside if wall else " " * inside
            return f"[{glyph * inside if wall else glyph.center(inside)}]", f"[{fill}]", style + Style(bold=True)
        if (i, j) == self.cursor:
            return ("·" if glyph == "█" else glyph).center(w), " " * w, style + CURSOR
        if wall:
            return glyph * w, glyph * w, style
        return glyph.center(w), " " * w, style

    def _glyph(self, char: str) -> tuple[str, Style]:
        cell = self.draft.legend.get(char)
        if cell is None:
            return "?", UNKNOWN
        if cell.kind == "wall":
            return "█", WALL
        # A cell of its own (its own reward or on_enter) shows its own character.
        glyph = GLYPHS[cell.kind] if char in (KIND_CHARS[cell.kind], "F") else char
        return glyph, FIXED.get(cell.kind, START if cell.kind == "start" else PLAIN)

    def refresh_map(self) -> None:
        """Redraw after the draft changed size or content."""
        i, j = self.cursor
        nrows, ncols = self.draft.shape
        self.cursor = (min(i, nrows - 1), min(j, ncols - 1))
        self.refresh(layout=True)

    # --- editing ---------------------------------------------------------------------------
    def _edit(self, change) -> None:
        try:
            change()
        except RlplayError as exc:
            self.notify(str(exc), title="Not done", severity="warning", timeout=4)
            return
        self.refresh_map()
        self.post_message(self.Edited())

    def action_move(self, di: int, dj: int) -> None:
        nrows, ncols = self.draft.shape
        i, j = self.cursor
        self.cursor = (min(max(i + di, 0), nrows - 1), min(max(j + dj, 0), ncols - 1))
        self.refresh()
        self.post_message(self.Moved())

    def action_paint(self, kind: str) -> None:
        self.brush = kind
        self._edit(lambda: self.draft.paint(*self.cursor, kind))

    def action_paint_brush(self) -> None:
        self.action_paint(self.brush)

    def action_on_enter(self) -> None:
        from rlplay.core.world.scenes import ON_ENTER

        cell = self.draft.cell(*self.cursor)
        # A teleport cell (made in the file, with its target) cycles on to "none".
        known = cell is not None and cell.on_enter in ON_ENTER
        after = ON_ENTER[(ON_ENTER.index(cell.on_enter) + 1) % len(ON_ENTER)] if known else "none"
        self._edit(lambda: self.draft.set_cell(*self.cursor, on_enter=after))

    def action_resize(self, what: str, change: int) -> None:
        i, j = self.cursor
        calls = {("row", 1): lambda: self.draft.insert_row(i), ("row", -1): lambda: self.draft.delete_row(i),
                 ("column", 1): lambda: self.draft.insert_column(j), ("column", -1): lambda: self.draft.delete_column(j)}
        self._edit(calls[what, change])

    def action_wind(self, change: int) -> None:
        self._edit(lambda: self.draft.nudge_wind(self.cursor[1], change))

    def action_undo(self) -> None:
        self._edit(lambda: self.draft.undo() or self.notify("nothing to undo", timeout=2))

    def action_redo(self) -> None:
        self._edit(lambda: self.draft.redo() or self.notify("nothing to redo", timeout=2))

    # --- the mouse: click to paint with the brush, drag to paint on -------------------------
    def _cell_at(self, event: events.MouseEvent) -> tuple[int, int] | None:
        offset = event.get_content_offset(self)
        if offset is None:
            return None
        w, h = self.cell_shape()
        i, j = offset.y // h, offset.x // w
        nrows, ncols = self.draft.shape
        return (i, j) if 0 <= i < nrows and 0 <= j < ncols else None

    def on_mouse_down(self, event: events.MouseDown) -> None:
        cell = self._cell_at(event)
        if cell is None:
            return
        self.focus()
        self.capture_mouse()
        self._stroke = True
        self.draft.begin()  # one stroke, one undo
        self.cursor = cell
        self.action_paint_brush()
        self.post_message(self.Moved())

    def on_mouse_move(self, event: events.MouseMove) -> None:
        cell = self._cell_at(event) if self._stroke else None
        if cell is not None and cell != self.cursor:
            self.cursor = cell
            self.action_paint_brush()
            self.post_message(self.Moved())

    def on_mouse_up(self, event: events.MouseUp) -> None:
        self._end_stroke()

    def on_blur(self) -> None:
        self._end_stroke()

    def _end_stroke(self) -> None:
        if self._stroke:
            self._stroke = False
            self.release_mouse()
            self.draft.end()
