"""The race table (one row per contestant, the selected one marked) and a contestant's world."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any, Mapping, Sequence

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static

from rlplay.core.envs.gridworld import GridWorld
from rlplay.core.race.table import SHORT_HEADER, TABLE_HEADER, Row, cells
from rlplay.tui.widgets.grid_view import GridView
from rlplay.tui.widgets.race_plot import colour, hex_colour


class RaceTable(Static):
    """Contestant, seeds, episodes, last-100 return (mean over seeds, and the seeds' range),
    greedy evaluation, solved at. Every header reads whole: shorter words where the long ones do
    not fit, and a cell is cut before a header is."""

    DEFAULT_CSS = """
    RaceTable { height: auto; }
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("", **kwargs)
        self._key: tuple | None = None
        self._rows = -1
        self._shown: tuple[Sequence[Row], int] = ((), 0)

    def on_resize(self) -> None:
        self.show(*self._shown)

    def show(self, rows: Sequence[Row], selected: int) -> None:
        self._shown = (rows, selected)
        width = self.content_size.width
        key = (tuple(cells(row) for row in rows), selected, width)
        if key == self._key:
            return
        self._key = key
        # Each column is padded by one on both sides; the mark column is 1 wide.
        header = TABLE_HEADER if sum(len(h) + 2 for h in TABLE_HEADER) + 3 <= width else SHORT_HEADER
        table = Table(box=None, padding=(0, 1), header_style="bold", expand=True)
        table.add_column(" ", width=1)
        for i, name in enumerate(header):
            table.add_column(name, justify="left" if i == 0 else "right", no_wrap=True, min_width=len(name))
        for i, line in enumerate(key[0]):
            mark = Text("▶" if i == selected else " ", style="bold")
            table.add_row(mark, Text(line[0], style=f"bold {hex_colour(colour(i))}"), *line[1:])
        self.update(table, layout=len(rows) != self._rows)  # the same rows: the same size, no layout pass
        self._rows = len(rows)


class ContestantWorld(Vertical):
    """One contestant's grid world: greedy arrows and values of the seed it shows."""

    DEFAULT_CSS = """
    ContestantWorld { width: auto; height: auto; border: round $primary 60%; padding: 0 1; }
    ContestantWorld.-selected { border: round $accent; }
    """

    def __init__(self, index: int, name: str, env: GridWorld, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.index, self.name_, self.env = index, name, env
        self.styles.min_width = len(name) + 16  # room for "name · seed N" in the border

    def compose(self) -> ComposeResult:
        grid = GridView(self.env)
        grid.show_trail = False  # many seeds, one picture: the learned policy, not one seed's walk
        yield grid

    def show(self, seed: int, view: Mapping[str, Any] | None, selected: bool) -> None:
        title = f"[{hex_colour(colour(self.index))}]{self.name_}[/] · seed {seed}"
        if title != self.border_title:
            self.border_title = title
        self.set_class(selected, "-selected")
        if view is not None:
            self.query_one(GridView).show(SimpleNamespace(**view))  # obs, trail, view: what a snapshot has
