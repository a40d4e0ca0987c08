"""The grid world drawn in text: cells tinted by value, greedy arrows, the trail and the agent.

DP agents hand over their policy π(a|s): every action with π > 0 gets an arrow, and where the
cells have room their values are written on them as numbers. The wind's strength is drawn
under each column.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rich.style import Style
from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from rlplay.core.envs.gridworld import GridWorld
from rlplay.tui.widgets.palette import DEFAULT_SCALE, fmt, scale_styles, value_colour
from rlplay.tui.widgets.theme_colours import GridColours, grid_colours

ARROWS = {"up": "↑", "right": "→", "down": "↓", "left": "←",
          "up-right": "↗", "down-right": "↘", "down-left": "↙", "up-left": "↖", "stay": "○"}
NUMBER_WIDTH = 7  # a cell with its value written on it: "-14.00" and a space
GLYPHS = {"wall": "█", "start": "S", "goal": "G", "hole": "H", "cliff": "C", "floor": " "}
FIXED = {  # cells whose colour says what they are, not their value
    "goal": Style(color="black", bgcolor="rgb(90,200,110)", bold=True),
    "hole": Style(color="white", bgcolor="rgb(25,25,70)", bold=True),
    "cliff": Style(color="white", bgcolor="rgb(110,20,20)", bold=True),
}
WALL = Style(color="rgb(120,120,120)")
PLAIN = Style(bgcolor="rgb(45,45,60)")
UNMODELLED = Style(bgcolor="rgb(22,22,28)")  # a cell a model-based agent (Dyna-Q) has not seen yet
AGENT = Style(color="rgb(255,220,60)", bold=True)
TRAIL = Style(color="rgb(240,200,90)")
ARROW = Style(color="rgb(220,220,230)")
WIND = Style(color="rgb(140,180,230)")


class GridView(Widget):
    """A grid world; call :meth:`show` with each new snapshot, it redraws only on change."""

    DEFAULT_CSS = """
    GridView { width: auto; height: auto; }
    """

    show_values: reactive[bool] = reactive(True, layout=True)
    show_policy: reactive[bool] = reactive(True, layout=True)
    show_trail: reactive[bool] = reactive(True, layout=True)

    def __init__(self, env: GridWorld, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.env = env
        self.kinds = env.kinds.ravel().tolist()
        self.arrows = [ARROWS.get(name, "?") for name in env.action_names]
        self._key: tuple | None = None
        self._agent: int | None = None
        self._values: np.ndarray | None = None
        self._greedy: np.ndarray | None = None
        self._policy: np.ndarray | None = None  # π(a|s) from DP agents
        self._trail: frozenset[int] = frozenset()
        self._known: frozenset[int] | None = None  # the states the agent's model knows, if it has one
        self._legend_size: list[int] = []
        self.colours = GridColours(FIXED, WALL, PLAIN, AGENT, TRAIL, ARROW, DEFAULT_SCALE)

    def on_mount(self) -> None:
        self._theme_changed()
        self.app.theme_changed_signal.subscribe(self, lambda _theme: self._theme_changed())

    def _theme_changed(self) -> None:
        self.colours = grid_colours(self.app.get_css_variables())
        self.refresh()

    def show(self, snap: Any) -> None:
        view = snap.view
        values = None if view.values is None else np.asarray(view.values, dtype=np.float64)
        policy = view.policy
        known = view.stats.get("model_states")
        key = (snap.obs, snap.trail, None if values is None else values.tobytes(),
               None if view.greedy is None else np.asarray(view.greedy).tobytes(),
               None if policy is None else np.asarray(policy).tobytes(), known)
        if key == self._key:
            return
        self._key = key
        self._agent = int(snap.obs)
        self._values, self._greedy, self._policy = values, view.greedy, policy
        self._trail = frozenset(snap.trail)
        self._known = known
        # A layout pass costs far more than a repaint: only when the legend's size changed.
        legend = [line.cell_len for line in self._legend(self._cell_width())]
        self.refresh(layout=legend != self._legend_size)
        self._legend_size = legend

    def _cell_width(self) -> int:
        room = self.parent.size.width if self.parent is not None else 80
        if self._policy is not None and self.show_values and self.env.ncols * NUMBER_WIDTH <= room:
            return NUMBER_WIDTH
        for width in (3, 2, 1):
            if self.env.ncols * width <= room:
                return width
        return 1

    def get_content_width(self, container, viewport) -> int:
        w = self._cell_width()
        return max(self.env.ncols * w, *(line.cell_len for line in self._legend(w)))

    def get_content_height(self, container, viewport, width: int) -> int:
        w = self._cell_width()
        lines_per_row = 2 if w == NUMBER_WIDTH else 1
        return self.env.nrows * lines_per_row + bool(self.env.spec_grid.wind) + len(self._legend(w))

    def _range(self) -> tuple[float, float]:
        v = self._values
        if v is None:
            return 0.0, 0.0
        open_cells = [i for i, k in enumerate(self.kinds) if k in ("floor", "start")]
        sel = v[open_cells] if open_cells else v
        return float(sel.min()), float(sel.max())

    def render(self) -> Text:
        w = self._cell_width()
        ncols = self.env.ncols
        low, high = self._range()
        tint = self.show_values and self._values is not None and high > low
        FIXED, WALL, PLAIN, AGENT, TRAIL, ARROW, scale = self.colours  # the theme's
        text = Text(no_wrap=True, overflow="crop")
        for s, kind in enumerate(self.kinds if w != NUMBER_WIDTH else ()):
            if s and s % ncols == 0:
                text.append("\n")
            if kind == "wall":
                text.append("█" * w, WALL)
                continue
            style = FIXED.get(kind)
            if style is None and self._known is not None and s not in self._known:
                style = UNMODELLED
            if style is None:
                style = Style(bgcolor=value_colour(float(self._values[s]), low, high, scale)) if tint else PLAIN
            glyph = GLYPHS[kind]
            if s == self._agent:
                glyph, style = "●", style + AGENT
            elif kind in ("floor", "start"):
                on_trail = self.show_trail and s in self._trail
                if self.show_policy and self._greedy is not None and self._values is not None and high > low:
                    glyph = self._arrows(s, w)
                    style = style + (TRAIL if on_trail else ARROW)
                elif on_trail:
                    glyph, style = "·" if kind == "floor" else glyph, style + TRAIL
            text.append(glyph.center(w) if w > 1 else glyph, style)
        if w == NUMBER_WIDTH:
            text = self._cells_with_numbers(low, high, tint)
        if self.env.spec_grid.wind:
            text.append("\n")
            text.append(self._wind_row(w))
        for line in self._legend(w):
            text.append("\n")
            text.append(line)
        return text

    def _arrows(self, s: int, w: int) -> str:
        """The greedy action's arrow, or with a policy one for every action it may take (a mark if they do not fit)."""
        if self._policy is None:
            return self.arrows[int(self._greedy[s])]
        taken = [self.arrows[a] for a in np.flatnonzero(self._policy[s] > 0)]
        if len(taken) <= w:
            return "".join(taken)
        return "+" if len(self.arrows) == 4 else "*"

    def _cells_with_numbers(self, low: float, high: float, tint: bool) -> Text:
        """Two lines per cell row: the value as a number, then the policy's arrows (or the agent)."""
        ncols, w = self.env.ncols, NUMBER_WIDTH
        FIXED, WALL, PLAIN, AGENT, TRAIL, ARROW, scale = self.colours  # the theme's
        text = Text(no_wrap=True, overflow="crop")
        for i in range(self.env.nrows):
            for line in (0, 1):
                if i or line:
                    text.append("\n")
                for s in range(i * ncols, (i + 1) * ncols):
                    kind = self.kinds[s]
                    if kind == "wall":
                        text.append("█" * w, WALL)
                        continue
                    style = FIXED.get(kind)
                    if style is None:
                        style = Style(bgcolor=value_colour(float(self._values[s]), low, high, scale)) if tint else PLAIN
                    if line == 0:
                        glyph = fmt(float(self._values[s])) if kind in ("floor", "start") else GLYPHS[kind]
                    elif s == self._agent:
                        glyph, style = "●", style + AGENT
                    elif kind in ("floor", "start") and self.show_policy:
                        glyph, style = self._arrows(s, w - 1), style + (TRAIL if self.show_trail and s in self._trail else ARROW)
                    else:
                        glyph = "S" if kind == "start" else ""
                    text.append(glyph.center(w), style)
        return text

    def _wind_row(self, w: int) -> Text:
        """The wind's strength under each column (blank where calm); ± where it varies at random."""
        grid = self.env.spec_grid
        row = Text(no_wrap=True, overflow="crop")
        for strength in grid.wind or ():
            mark = f"{strength}±" if strength and grid.stochastic_wind and w > 1 else str(strength) if strength else "·"
            row.append(mark.center(w) if w > 1 else mark[0], WIND)
        return row

    def _legend(self, w: int) -> list[Text]:
        """What the colours mean: one line if it fits the map's width, else two."""
        kinds = self._legend_line(w)
        scale = Text(no_wrap=True, overflow="crop")
        low, high = self._range()
        if self.show_values and self._values is not None and high > low:
            scale.append(f"{fmt(low)} ", "dim")
            for style in scale_styles(low, high, 6, self.colours.scale):
                scale.append(" ", style)
            scale.append(f" {fmt(high)}", "dim")
        else:
            scale.append("values " + ("off" if not self.show_values else "all equal"), "dim")
        room = max(self.env.ncols * w, 30)
        if kinds.cell_len + 2 + scale.cell_len <= room:
            return [Text.assemble(kinds, "  ", scale)]
        return [kinds, scale]

    def _legend_line(self, w: int) -> Text:
        present = set(self.kinds)
        FIXED, WALL, AGENT = self.colours.fixed, self.colours.wall, self.colours.agent  # the theme's
        line = Text(no_wrap=True, overflow="crop")
        line.append("●", AGENT)
        line.append(" agent ", "dim")
        for kind in ("goal", "hole", "cliff"):
            if kind in present:
                line.append(GLYPHS[kind], FIXED[kind])
                line.append(f" {kind} ", "dim")
        if "wall" in present:
            line.append("█", WALL)
            line.append(" wall", "dim")
        if self.env.spec_grid.wind:
            line.append(" 1", WIND)
            line.append(" wind ↑", "dim")
        if self._known is not None:
            line.append("  ")
            line.append(" ", UNMODELLED)
            line.append(" not in model", "dim")
        return line
