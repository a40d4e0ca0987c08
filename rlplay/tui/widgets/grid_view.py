"""The grid world drawn in text: cells tinted by value, greedy arrows, the trail and the agent.

Each cell is as big as the panel allows (:mod:`rlplay.tui.widgets.sizing`): a small world fills its
panel, a big one is drawn a character per cell. A frame costs the same on any size of world: only
the cells on screen are drawn (line by line, no layout of the whole map), and on a world bigger
than the panel the view follows the agent, centred on it: a pure function of where it is and of
the panel's size, so which positions a poll happened to see never changes the picture. :meth:`GridView.watched` tells the session which
states that is, so it copies only those while training.

DP agents hand over their policy π(a|s): every action with π > 0 gets an arrow, and where the
cells have room their values are written on them as numbers, over the arrows. The wind's
strength is drawn under each column.

With the optimum overlay (``optimum_mode``) cells whose greedy action is not optimal are marked,
the tint can show V* or the error V − V*, and a line compares the whole policy with π*.
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import numpy as np
from rich.style import Style
from rich.text import Text
from textual.geometry import Region
from textual.reactive import reactive
from textual.strip import Strip
from textual.widget import Widget

from rlplay.core.envs.gridworld import GridWorld
from rlplay.core.run.watch import GridWindow, window
from rlplay.tui.widgets.grid_rows import row_keys
from rlplay.tui.widgets.grid_cells import (
    AGENT,
    ARROW,
    ARROWS,
    Cell,
    FIXED,
    StyleSums,
    GLYPHS,
    LOOP,
    NOT_OPTIMAL,
    NOT_OPTIMAL_GLYPH,
    PATH,
    PLAIN,
    TRAIL,
    UNMODELLED,
    WALL,
    arrows_text,
    cell_line,
    kinds_line,
    optimum_lines,
    tint,
    wind_row,
)
from rlplay.tui.widgets.sizing import GROW_SHARE, NUMBER_WIDTH, cell_size, panel_room
from rlplay.tui.widgets.palette import DEFAULT_SCALE, fmt, scale_styles, value_colours
from rlplay.tui.widgets.theme_colours import GridColours, grid_colours

OPTIMUM_MODES = ("off", "marks", "V*", "V − V*")  # what `o` cycles through
MIN_ROWS = 3


class CellsOnScreen(NamedTuple):
    """How a frame is laid out: each cell's characters and lines, the rows and columns on screen, the legend."""

    w: int
    h: int
    rows: int
    cols: int
    legend: list[Text]


class GridView(Widget):
    """A grid world; call :meth:`show` with each new snapshot, it redraws only on change."""

    DEFAULT_CSS = """
    GridView { width: auto; height: auto; }
    """

    show_values: reactive[bool] = reactive(True, init=False)  # v, p, t: a layout pass only if the size changes
    show_policy: reactive[bool] = reactive(True, init=False)
    show_trail: reactive[bool] = reactive(True, init=False)
    optimum_mode: reactive[str] = reactive("off", layout=True)

    def __init__(self, env: GridWorld, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.env = env
        self.kinds = env.kinds.ravel().tolist()
        self._present = set(self.kinds)
        self._open = np.isin(env.kinds.ravel(), ("floor", "start"))
        self.arrows = [ARROWS.get(name, "?") for name in env.action_names]
        self._key: tuple | None = None
        self._agent: int | None = None
        self._values: np.ndarray | None = None  # of the cells on screen (rows × cols), None: no values
        self._greedy: np.ndarray | None = None
        self._policy: np.ndarray | None = None  # π(a|s) from DP agents, every state
        self._known: frozenset[int] | None = None  # the states the agent's model knows, if it has one
        self._wrong: np.ndarray | None = None  # on screen: the greedy action is not optimal
        self._trail: frozenset[int] = frozenset()
        self.marked: tuple[frozenset[int], frozenset[int]] = (frozenset(), frozenset())  # g: a path's cells, its loop's
        self._origin = (0, 0)  # the top-left cell on screen
        self._range = (0.0, 0.0)
        self._optimum: Any = None
        self._report: Any = None
        self._drawn_size = (0, 0)  # (width, height) at the last refresh
        self._frame: tuple[tuple[int, int], list[Text]] | None = None  # what this render draws
        self._snap: Any = None
        self._colours: list | None = None  # (r, g, b) of each cell on screen
        self._finite: list | None = None
        self._prepared_for = (0, 0)  # the (rows, columns) the arrays above were cut for
        self._greedy_rows: list | None = None  # the same as lists, a row each: drawn cell by cell
        self._wrong_rows: list | None = None
        self._strips: dict[int, tuple[tuple, list[Strip]]] = {}  # row on screen -> (what it draws, its lines)
        self._sums = StyleSums()
        self.colours = GridColours(FIXED, WALL, PLAIN, AGENT, TRAIL, ARROW, DEFAULT_SCALE)

    def on_mount(self) -> None:
        self._theme_changed()
        self.app.theme_changed_signal.subscribe(self, lambda _theme: self._theme_changed())

    def _theme_changed(self) -> None:
        self.colours = grid_colours(self.app.get_css_variables())
        self._key = None  # the tints are computed when a snapshot is prepared
        if self._snap is not None:
            self._prepare(self._snap)
        self.refresh()

    def _toggled(self) -> None:
        """What the cells show changed, and their size seldom does (a DP agent's numbers, a legend
        that wraps): a layout pass, several ms of the key's time to the screen, only then."""
        size = self._content_size(self.cells_on_screen())
        self.refresh(layout=size != self._drawn_size)
        self._drawn_size = size

    watch_show_values = watch_show_policy = watch_show_trail = _toggled

    # --- what is on screen -----------------------------------------------------------------
    def cells_on_screen(self) -> CellsOnScreen:
        """Each cell's size, the cells that fit and the legend: the width decides the cells' width,
        what is left of the panel's height under the legend their lines, then how many rows fit."""
        nrows, ncols = self.env.nrows, self.env.ncols
        width, height = panel_room(self)
        numbers = self._policy is not None and self.show_values
        w = cell_size(nrows, ncols, width, height, numbers)[0]
        laid_out = self.parent is not None and self.parent.size.width > 0
        cols = min(ncols, max(width // w, 1)) if laid_out else ncols
        legend = self._legend(w, cols)
        if height is None:
            return CellsOnScreen(*cell_size(nrows, ncols, width, None, numbers), nrows, cols, legend)
        room = height - len(legend) - self._wind_lines()
        # Two legend lines kept for the cells' height: a legend that wraps now and then must not resize them.
        grow = panel_room(self, GROW_SHARE)[1] or height
        w, h = cell_size(nrows, ncols, width, max(grow - max(len(legend), 2) - self._wind_lines(), 1), numbers)
        return CellsOnScreen(w, h, min(nrows, max(room // h, MIN_ROWS)), cols, legend)

    def shown(self) -> tuple[int, int]:
        """(rows, columns) of cells that fit the panel (its container's max-height): the whole world when it fits."""
        layout = self.cells_on_screen()
        return layout.rows, layout.cols

    def _wind_lines(self) -> int:
        return 1 if self.env.spec_grid.wind else 0

    def _origin_for(self, state: int, shown: tuple[int, int]) -> tuple[int, int]:
        r, c = divmod(int(state), self.env.ncols)
        return window(r, shown[0], self.env.nrows), window(c, shown[1], self.env.ncols)

    def watched(self) -> GridWindow | None:
        """For the session: obs -> the states on screen when the agent is there (None: all of them)."""
        shown = self.shown()
        return None if shown == (self.env.nrows, self.env.ncols) else GridWindow(shown, self.env.nrows, self.env.ncols)

    def set_optimum(self, optimum: Any, report: Any) -> None:
        """The world's optimum (rlplay.core.optimum.Optimum) and the policy's report, or None."""
        if optimum is not self._optimum or report is not self._report:
            self._optimum, self._report = optimum, report
            self._key = None

    # --- drawing ---------------------------------------------------------------------------
    def mark_path(self, cells: Any = (), loop: Any = ()) -> None:
        """Draw a path's cells in their own colour, its loop in another (nothing: no path)."""
        self.marked = (frozenset(cells), frozenset(loop))
        self.refresh()

    def show(self, snap: Any) -> None:
        self._snap = snap
        self._prepare(snap)

    def _prepare(self, snap: Any) -> None:
        view = snap.view
        shown = self.shown()
        top, left = self._origin_for(snap.obs, shown)
        cells = (slice(top, top + shown[0]), slice(left, left + shown[1]))
        grid = (self.env.nrows, self.env.ncols)
        values = None if view.values is None else np.asarray(view.values, dtype=np.float64).reshape(grid)[cells]
        greedy = None if view.greedy is None else np.asarray(view.greedy).reshape(grid)[cells]
        policy, known = view.policy, view.stats.get("model_states")
        key = (snap.obs, snap.trail, shown, None if values is None else values.tobytes(),
               None if policy is None else np.asarray(policy).tobytes(), known,
               None if greedy is None else greedy.tobytes(), self.optimum_mode, id(self._optimum), id(self._report))
        if key == self._key:
            return
        self._key = key
        self._agent, self._origin, self._prepared_for = int(snap.obs), (top, left), shown
        self._greedy, self._trail = greedy, frozenset(snap.trail)
        self._policy, self._known = policy, known
        self._values, self._wrong = self._overlay(values, greedy, cells)
        self._greedy_rows = None if greedy is None else greedy.tolist()
        self._wrong_rows = None if self._wrong is None else self._wrong.tolist()
        self._range = self._range_of(self._values, cells)
        low, high = self._range
        # The tint of every cell on screen in one numpy pass; NaN (not copied yet) stays plain.
        self._colours = None if self._values is None else value_colours(self._values, low, high, self.colours.scale).tolist()
        self._finite = None if self._values is None else np.isfinite(self._values).tolist()
        # A layout pass costs far more than a repaint: only when the widget's size changed; and a
        # repaint only of the rows whose cells changed (the legend's lines always).
        layout = self.cells_on_screen()
        size = self._content_size(layout)
        if size != self._drawn_size:
            self.refresh(layout=True)
        else:
            self._refresh_rows(layout)
        self._drawn_size = size

    def _refresh_rows(self, layout: CellsOnScreen) -> None:
        keys = self._row_keys(layout, self.rich_style)
        dirty = [y for y, key in enumerate(keys) if self._strips.get(y, ((),))[0] != key]
        if len(dirty) == len(keys):
            self.refresh()
            return
        width, h = self.size.width, layout.h
        below = layout.rows * h
        self.refresh(*(Region(0, y * h, width, h) for y in dirty), Region(0, below, width, max(self.size.height - below, 0)))

    def _overlay(self, values: np.ndarray | None, greedy: np.ndarray | None,
                 cells: tuple[slice, slice]) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The values the tint shows (V, V* or V − V*) and where greedy is not optimal, on screen."""
        opt, mode = self._optimum, self.optimum_mode
        if opt is None or mode == "off":
            return values, None
        grid = (self.env.nrows, self.env.ncols)
        wrong = None
        if greedy is not None:
            optimal = opt.optimal.reshape(*grid, -1)[cells]
            chosen = np.take_along_axis(optimal, greedy[..., None].astype(np.int64), axis=2)[..., 0]
            wrong = opt.reachable.reshape(grid)[cells] & ~chosen
        best = opt.values.reshape(grid)[cells]
        if mode == "V*":
            return best, wrong
        if mode == "V − V*":
            return (None if values is None else values - best), wrong
        return values, wrong

    def _range_of(self, values: np.ndarray | None, cells: tuple[slice, slice]) -> tuple[float, float]:
        if values is None:
            return 0.0, 0.0
        open_cells = self._open.reshape(self.env.nrows, self.env.ncols)[cells]
        sel = values[open_cells] if open_cells.any() else values
        sel = sel[np.isfinite(sel)]
        if not sel.size:
            return 0.0, 0.0
        low, high = float(sel.min()), float(sel.max())
        if self.optimum_mode == "V − V*" and self._optimum is not None:  # centred on no error at all
            low, high = -max(abs(low), abs(high)), max(abs(low), abs(high))
        return low, high

    def _content_size(self, layout: CellsOnScreen) -> tuple[int, int]:
        return (max(layout.cols * layout.w, *(line.cell_len for line in layout.legend)),
                layout.rows * layout.h + self._wind_lines() + len(layout.legend))

    def get_content_width(self, container, viewport) -> int:
        return self._content_size(self.cells_on_screen())[0]

    def get_content_height(self, container, viewport, width: int) -> int:
        return self._content_size(self.cells_on_screen())[1]

    def render_lines(self, crop: Region) -> list[Strip]:
        if self.shown() != self._prepared_for and self._snap is not None:  # resized since the last snapshot
            self._prepare(self._snap)
        layout = self.cells_on_screen()  # once per render, not per line
        if (layout.rows, layout.cols) != self._prepared_for:
            self._values = self._greedy = self._wrong = self._colours = None  # nothing to draw until prepared
            self._greedy_rows = self._wrong_rows = None
        base = self.rich_style
        self._frame = (layout, base, self._row_keys(layout, base))
        try:
            return super().render_lines(crop)
        finally:
            self._frame = None

    def render_line(self, y: int) -> Strip:
        if self._frame is None:
            layout = self.cells_on_screen()
            self._frame = (layout, self.rich_style, self._row_keys(layout, self.rich_style))
        layout, base, keys = self._frame
        if y < layout.rows * layout.h:
            row = y // layout.h
            drawn = self._strips.get(row)
            if drawn is None or drawn[0] != keys[row]:  # a row unchanged since it was drawn is not drawn again
                cells, w, h = self._row(row, layout), layout.w, layout.h
                drawn = self._strips[row] = (keys[row], [Strip(cell_line(cells, line, w, h, base, self._sums)) for line in range(h)])
            return drawn[1][y % layout.h]
        y -= layout.rows * layout.h
        if y < self._wind_lines():
            wind = wind_row(self.env.spec_grid, self._origin[1], layout.cols, layout.w)
            return Strip(wind.render(self.app.console)).apply_style(base)
        y -= self._wind_lines()
        if y < len(layout.legend):
            return Strip(layout.legend[y].render(self.app.console)).apply_style(base)
        return Strip.blank(self.size.width, base)

    def _row(self, y: int, layout: CellsOnScreen) -> list[Cell]:
        """Row ``y`` on screen, each cell as drawn; with room (DP agents) a value written over the arrows."""
        w, cols = layout.w, layout.cols
        ncols = self.env.ncols
        top, left = self._origin
        low, high = self._range
        values, greedy, wrong = self._values, self._greedy, self._wrong
        tinted = self.show_values and values is not None and self._colours is not None and high > low
        colours, finite = (self._colours[y], self._finite[y]) if tinted else ((), ())
        greedy_row = self._greedy_rows[y] if greedy is not None and self._greedy_rows is not None else ()
        wrong_row = self._wrong_rows[y] if wrong is not None and self._wrong_rows is not None else ()
        arrows = self.show_policy and greedy is not None and values is not None and high > low
        with_numbers = w >= NUMBER_WIDTH and layout.h >= 2 and self._policy is not None and self.show_values
        known, agent, show_trail, (path, loop) = self._known, self._agent, self.show_trail, self.marked
        kinds, trail, sums = self.kinds, self._trail, self._sums
        FIXED, WALL, PLAIN, AGENT, TRAIL, ARROW, _ = self.colours  # the theme's
        cells = []
        for x in range(cols):
            s = (top + y) * ncols + left + x
            kind = kinds[s]
            if kind == "wall":
                cells.append(Cell("█" * w, WALL, None, WALL, fill="█"))
                continue
            style = FIXED.get(kind)
            if style is None:
                style = tint(*colours[x]) if tinted and finite[x] else PLAIN
                if known is not None and s not in known:
                    style = UNMODELLED
            glyph, number, plain = GLYPHS[kind], None, style
            if with_numbers:
                number = fmt(float(values[y, x])) if kind in ("floor", "start") and values is not None else glyph
                glyph, style = self._under_number(s, kind, style, greedy_row[x] if greedy_row else 0, w)
            elif s == agent:
                glyph, style = "●", sums[style, AGENT]
            elif kind in ("floor", "start"):
                on_trail = show_trail and s in trail
                mistaken = wrong is not None and wrong_row[x]
                if arrows:
                    glyph = self._arrows(s, greedy_row[x], w)
                    style = sums[style, NOT_OPTIMAL if mistaken else TRAIL if on_trail else ARROW]
                elif mistaken:
                    glyph, style = NOT_OPTIMAL_GLYPH, sums[style, NOT_OPTIMAL]
                elif on_trail:
                    glyph, style = "·" if kind == "floor" else glyph, sums[style, TRAIL]
            if s in path and kind in ("floor", "start"):
                mark = LOOP if s in loop else PATH
                style, plain = sums[style, mark], sums[plain, mark]
            cells.append(Cell(glyph, style, number, plain))
        return cells

    def _row_keys(self, layout: CellsOnScreen, base: Style) -> list[tuple]:
        return row_keys(self, layout, base)

    def _arrows(self, s: int, greedy: int, w: int) -> str:
        return arrows_text(self.arrows, greedy, w, None if self._policy is None else self._policy[s])

    def _under_number(self, s: int, kind: str, style: Style, greedy: int, w: int) -> tuple[str, Style]:
        """What a cell with its value written on it shows under the value: the agent or the policy's arrows."""
        AGENT, TRAIL, ARROW = self.colours.agent, self.colours.trail, self.colours.arrow  # the theme's
        if s == self._agent:
            return "●", style + AGENT
        if kind in ("floor", "start") and self.show_policy and self._greedy is not None:
            return self._arrows(s, int(greedy), w - 1), style + (TRAIL if self.show_trail and s in self._trail else ARROW)
        return ("S" if kind == "start" else ""), style

    def _legend(self, w: int, cols: int) -> list[Text]:
        """What the colours mean: one line if it fits the map's width, else two; then the optimum."""
        kinds = kinds_line(self._present, self.colours, bool(self.env.spec_grid.wind), self._known is not None)
        scale = Text(no_wrap=True, overflow="crop")
        low, high = self._range
        overlay = self._optimum is not None and self.optimum_mode != "off"
        if self.show_values and self._values is not None and high > low:
            if overlay and self.optimum_mode != "marks":
                scale.append(f"{self.optimum_mode} ", "bold")
            scale.append(f"{fmt(low)} ", "dim")
            for style in scale_styles(low, high, 6, self.colours.scale):
                scale.append(" ", style)
            scale.append(f" {fmt(high)}", "dim")
        else:
            scale.append("values " + ("off" if not self.show_values else "all equal"), "dim")
        room = max(cols * w, 30)
        lines = [Text.assemble(kinds, "  ", scale)] if kinds.cell_len + 2 + scale.cell_len <= room else [kinds, scale]
        if self.optimum_mode != "off":
            width = max(room, self.parent.size.width if self.parent is not None else room)
            lines += optimum_lines(self._optimum, self._report, self.show_policy, width)
        return lines

