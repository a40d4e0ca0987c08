"""What a grid world's cells look like, and the legend lines that explain it.

The glyphs and default colours of each kind of cell (the theme may recolour them, see
:mod:`rlplay.tui.widgets.theme_colours`), the policy's arrows, and the lines under the map: the
kinds of cell present, the wind under each column, and how the greedy policy compares with π*.
Pure functions of what they are given: :class:`~rlplay.tui.widgets.grid_view.GridView` draws.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING, Any, NamedTuple, Sequence

from rich.color import Color
from rich.segment import Segment
from rich.style import Style
from rich.text import Text

from rlplay.core.numbers import fmt
from rlplay.tui.widgets.theme_colours import GridColours

if TYPE_CHECKING:  # numpy where used: the first frame draws its cells before numpy is imported
    import numpy as np

ARROWS = {"up": "↑", "right": "→", "down": "↓", "left": "←",
          "up-right": "↗", "down-right": "↘", "down-left": "↙", "up-left": "↖", "stay": "○"}
GLYPHS = {"wall": "█", "start": "S", "goal": "G", "hole": "H", "cliff": "C", "floor": " "}
FIXED = {  # cells whose colour says what they are, not their value
    "goal": Style(color="black", bgcolor="rgb(90,200,110)", bold=True),
    "hole": Style(color="white", bgcolor="rgb(25,25,70)", bold=True),
    "cliff": Style(color="white", bgcolor="rgb(110,20,20)", bold=True),
}
WALL = Style(color="rgb(120,120,120)")
PLAIN = Style(bgcolor="rgb(45,45,60)")
AGENT = Style(color="rgb(255,220,60)", bold=True)
TRAIL = Style(color="rgb(240,200,90)")
ARROW = Style(color="rgb(220,220,230)")
UNMODELLED = Style(bgcolor="rgb(22,22,28)")  # a cell a model-based agent (Dyna-Q) has not seen yet
WIND = Style(color="rgb(140,180,230)")
NOT_OPTIMAL = Style(color="rgb(255,90,200)", bold=True)  # magenta: apart from the tint's red and green
NOT_OPTIMAL_GLYPH = "×"  # where arrows are off
PATH = Style(bgcolor="rgb(30,90,150)")  # the greedy path drawn by g
LOOP = Style(bgcolor="rgb(150,40,150)")  # the part of it that repeats for ever


class Cell(NamedTuple):
    """A cell as drawn: its glyph (and style) on its middle line, a value written above it if any,
    and the style (and character) of its other lines, as big as the cell is."""

    glyph: str
    style: Style
    number: str | None
    plain: Style
    fill: str = " "


class StyleSums(dict):
    """``sums[a, b]`` is ``a + b``, each pair summed once: a frame draws the same few pairs on every
    cell, and rich's ``Style.__add__`` per cell cost more than the rest of the cell."""

    LIMIT = 20_000  # pairs kept (tints × overlays); past it, start again

    def __missing__(self, pair: tuple[Style, Style]) -> Style:
        if len(self) > self.LIMIT:
            self.clear()
        total = self[pair] = pair[0] + pair[1]
        return total


def cell_line(cells: Sequence[Cell], line: int, w: int, h: int, base: Style, sums: StyleSums | None = None) -> list[Segment]:
    """Line ``line`` (of ``h``) of a row of cells ``w`` characters wide; ``sums``: the frame's styles summed so far.
    Neighbours in one style make one segment: every segment costs the compositor again at each frame."""
    sums = StyleSums() if sums is None else sums
    middle, top = (h - 1) // 2, (h - 2) // 2
    segments = []
    texts: list[str] = []
    last = None
    for glyph, style, number, plain, fill in cells:
        if number is None:
            text, style = (glyph, style) if line == middle else (None, plain)
        else:  # the value, and the glyph under it, around the middle
            text, style = (number, plain) if line == top else (glyph, style) if line == top + 1 else (None, plain)
        style = sums[base, style]
        if style != last and texts:
            segments.append(Segment("".join(texts), last))
            texts = []
        texts.append(fill * w if text is None else text.center(w) if w > 1 else text)
        last = style
    if texts:
        segments.append(Segment("".join(texts), last))
    return segments


@lru_cache(maxsize=4096)
def tint(r: int, g: int, b: int) -> Style:
    """A cell's background for its value's colour (cached: a frame asks for the same few again and again)."""
    return Style(bgcolor=Color.from_rgb(r, g, b))


def arrows_text(arrows: Sequence[str], greedy: int, w: int, policy: np.ndarray | None = None) -> str:
    """The greedy action's arrow, or with a policy (π(·|s)) one for every action it may take (a mark if they do not fit)."""
    if policy is None:
        return arrows[greedy]
    import numpy as np

    taken = [arrows[a] for a in np.flatnonzero(policy > 0)]
    if len(taken) <= w:
        return "".join(taken)
    return "+" if len(arrows) == 4 else "*"


def wind_row(grid: Any, left: int, cols: int, w: int) -> Text:
    """The wind's strength under each column on screen (blank where calm); ± where it varies at random."""
    row = Text(no_wrap=True, overflow="crop")
    for strength in (grid.wind or ())[left:left + cols]:
        mark = f"{strength}±" if strength and grid.stochastic_wind and w > 1 else str(strength) if strength else "·"
        row.append(mark.center(w) if w > 1 else mark[0], WIND)
    return row


def kinds_line(present: set[str], colours: GridColours, windy: bool, modelled: bool) -> Text:
    """The kinds of cell on this map and their colours; the wind and the model's unseen cells if any."""
    FIXED, WALL, AGENT = colours.fixed, colours.wall, colours.agent  # the theme's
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
    if windy:
        line.append(" 1", WIND)
        line.append(" wind ↑", "dim")
    if modelled:
        line.append("  ")
        line.append(" ", UNMODELLED)
        line.append(" not in model", "dim")
    return line


def optimum_lines(optimum: Any, report: Any, arrows_on: bool, room: int) -> list[Text]:
    """How the greedy policy compares with π*, in as few lines as fit ``room`` columns."""
    if optimum is None or report is None:
        return [Text("optimum: finding it…", "dim")]
    parts = [f"greedy policy optimal in {report.optimal_states} of {report.reachable_states} reachable states"]
    parts = parts if len(parts[0]) <= room else [f"optimal in {report.optimal_states} of {report.reachable_states} states"]
    import math

    if math.isfinite(report.max_error):
        parts += [f"max |V − V*| {fmt(report.max_error)}",
                  f"start value {fmt(report.start_value)} vs optimum {fmt(report.optimal_start_value)}"]
    lines = [Text("", no_wrap=True, overflow="crop")]
    for part in parts:
        if lines[-1].cell_len and lines[-1].cell_len + 3 + len(part) > room:
            lines.append(Text("", no_wrap=True, overflow="crop"))
        if lines[-1].cell_len:
            lines[-1].append(" · ", "dim")
        lines[-1].append(part)
    mark = Text.assemble((NOT_OPTIMAL_GLYPH if not arrows_on else "→", NOT_OPTIMAL), (" not optimal", "dim"))
    return [mark, *lines]
