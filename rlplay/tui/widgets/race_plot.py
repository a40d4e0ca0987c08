"""A race's returns: one line per contestant (the mean over its seeds) in a shaded band, the
greedy evaluations as dots, the scene's reference line and the selected contestant's setting
changes; the legend in the border title.

Colours are exact xterm-256 cube colours, so a 256-colour terminal shows them as they are and
two contestants never fold into one shade. Every series is thinned to the plot's width first,
so a long race costs what a short one costs to draw.
"""

from __future__ import annotations

import threading
from typing import Any, Sequence

import numpy as np
from rich.text import Text
from textual_plotext import PlotextPlot

from rlplay.core.race.runner import Curve
from rlplay.core.sweep.stats import y_limits
from rlplay.tui.widgets.plot_range import episode_ticks
from rlplay.tui.widgets.reward_plot import thin

# (line, band): blue, orange, green, magenta, yellow, cyan, red, violet; every channel in 0/95/135/175/215/255.
COLOURS = (((0, 135, 255), (0, 75, 135)), ((255, 135, 0), (135, 75, 0)), ((0, 215, 95), (0, 95, 55)),
           ((215, 95, 215), (95, 55, 95)), ((255, 215, 0), (95, 95, 0)), ((0, 215, 215), (0, 95, 95)),
           ((255, 95, 95), (135, 55, 55)), ((175, 135, 255), (75, 55, 135)))
REFERENCE = (95, 175, 95)
BAND_MARKER = "░"
EVAL_MARKER = "●"
SMALL_HEIGHT = 12  # rows of the panel below which the figure has no title line


def colour(i: int) -> tuple[int, int, int]:
    return COLOURS[i % len(COLOURS)][0]


def hex_colour(rgb: tuple[int, int, int]) -> str:
    return "#" + "".join(f"{c:02x}" for c in rgb)


class RacePlot(PlotextPlot):
    DEFAULT_CSS = """
    RacePlot { height: 1fr; min-height: 5; }
    """

    def __init__(self, names: Sequence[str], solved: float | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.names, self.solved = list(names), solved
        self._key: tuple | None = None
        self._text: Any = ""
        self._wanted: tuple | None = None  # the latest figure asked for: (curves, markers)
        self._lock = threading.Lock()
        self._building = False
        self._shown: tuple | None = None  # the latest (curves, markers) asked for
        self.border_title = self._legend(None, False)

    def on_resize(self) -> None:
        if self._shown is not None:  # paused or not, the figure is drawn anew at the new size
            self.show(*self._shown)

    def render(self) -> Any:
        # The figure is built off the UI thread (see show); Textual renders it again for any
        # layout pass, and that costs nothing.
        return self._text

    def _legend(self, band: str | None, evals: bool) -> str:
        parts = [f"[{hex_colour(colour(i))}]━ {name}[/]" for i, name in enumerate(self.names)]
        if band:
            parts.append(f"{BAND_MARKER} {band} of seeds")
        if self.solved is not None:
            parts.append(f"[{hex_colour(REFERENCE)}]─ solved {self.solved:g}[/]")
        if evals:
            parts.append(f"{EVAL_MARKER} greedy eval")
        return "  ".join(parts)

    def _band(self, c: Curve, columns: int, low_y: float, high_y: float) -> tuple[list[float], list[float]]:
        """Points filling the band, one per cell: every column across (however few episodes), every row between."""
        cell = (high_y - low_y) / max(self.size.height - 6, 1) or 1.0
        xs = np.linspace(float(c.episodes[0]), float(c.episodes[-1]), min(columns, 4 * len(c.episodes)))
        lows = np.clip(np.interp(xs, c.episodes, c.low), low_y, high_y)
        highs = np.clip(np.interp(xs, c.episodes, c.high), low_y, high_y)
        bx: list[float] = []
        by: list[float] = []
        for x, lo, hi in zip(xs, lows, highs):
            ys = np.append(np.arange(lo, hi, cell), hi)
            bx += [float(x)] * len(ys)
            by += ys.tolist()
        return bx, by

    def show(self, curves: Sequence[Curve | None], markers: tuple[int, tuple[tuple[int, str], ...]]) -> bool:
        """Draw anew if anything changed; ``markers``: (contestant, its setting changes). Whether it will.

        plotext builds a figure in pure Python (tens of ms): in a thread of its own, so the UI
        thread goes on drawing the other panels and answering keys meanwhile; the latest data
        wins. Tests (``app.deterministic``) build it at once, so a snapshot shows it.
        """
        self._shown = (curves, markers)
        key = (tuple(None if c is None else (c.episodes[-1], c.mean.tobytes(), c.eval_means) for c in curves),
               markers, self.size)
        if key == self._key:
            return False
        self._key = key
        with self._lock:
            self._wanted = (tuple(curves), markers)
            if self._building:
                return True  # the builder takes the latest when it is done with the one in hand
            self._building = True
        if getattr(self.app, "deterministic", False):
            self._build(lambda f: f())
        else:
            self.run_worker(lambda: self._build(self.app.call_from_thread), thread=True, group="race-plot",
                            exit_on_error=False)
        return True

    def _build(self, on_ui: Any) -> None:
        while True:
            with self._lock:
                wanted, self._wanted = self._wanted, None
                if wanted is None:
                    self._building = False
                    return
            text, legend = self._figure(*wanted)

            def shown(text: Any = text, legend: str = legend) -> None:
                self._text = text
                self.border_title = legend
                self.refresh()

            on_ui(shown)

    def _figure(self, curves: Sequence[Curve | None], markers: tuple[int, tuple[tuple[int, str], ...]]) -> tuple[Any, str]:
        """The figure as text, and the legend for the border."""
        drawn = [(i, c) for i, c in enumerate(curves) if c is not None]
        plt = self.plt
        plt.clear_data()
        plt.xlabel("episode")
        if not drawn:  # words, not an empty frame: plotext draws one smaller than the panel
            return Text("returns: no episode finished by every seed yet", style="dim"), \
                self._legend(None, False)
        window = drawn[0][1].window
        title = f"mean return over seeds, moving average of {window}" if window > 1 else "mean return over seeds"
        plt.title(title if self.size.height >= SMALL_HEIGHT else "")  # on a small screen the rows go to the curves
        limits = y_limits([c for _, c in drawn], True)
        low_y = limits[0] if limits else min(float(c.low.min()) for _, c in drawn)
        high_y = limits[1] if limits else max(float(c.high.max()) for _, c in drawn)
        if limits:
            plt.ylim(*limits)
        columns = max(self.size.width - 12, 20)
        for i, c in drawn:  # bands first: every line is drawn over every band
            plt.scatter(*self._band(c, columns, low_y, high_y), marker=BAND_MARKER, color=COLOURS[i % len(COLOURS)][1])
        for i, c in drawn:
            xs, ys = thin(c.episodes.tolist(), c.mean.tolist(), 2 * columns)
            plt.plot(xs, ys, marker="braille", color=colour(i))
        if self.solved is not None:
            plt.hline(self.solved, REFERENCE)
        evals = False
        for i, c in drawn:
            if c.eval_episodes:
                evals = True
                xs, ys = thin(list(c.eval_episodes), list(c.eval_means), columns)
                plt.scatter(xs, ys, marker=EVAL_MARKER, color=colour(i))
        selected, changes = markers
        first = int(drawn[0][1].episodes[0])
        for episode, _label in changes[-8:]:
            plt.vline(max(episode, first), colour(selected))
        plt.xticks(*episode_ticks(min(float(c.episodes[0]) for _, c in drawn), max(float(c.episodes[-1]) for _, c in drawn),
                                  columns))
        if changes:
            plt.title(f"{self.names[selected]}: " + "  ".join(f"{label} @{episode}" for episode, label in changes[-2:]))
        return PlotextPlot.render(self), self._legend(drawn[0][1].band, evals)
