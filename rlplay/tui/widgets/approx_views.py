"""Views of the function-approximation worlds: Mountain Car (the car on its hill and the learned
cost-to-go −max_a q̂ over position × velocity, Figure 10.1 live), the 1000-state random walk (v̂
over the states against the true values) and the short corridor (π(right) on the exact value curve).

Every drawing is a fixed number of cells: the cost-to-go comes from the agent at a fixed size
(``AgentView.surface``), curves are sampled at the drawn width (at most MAX_WIDTH; Mountain Car's
hill spans its panel), so a frame costs the same however long or fast the agent trains.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from rich.text import Text
from textual.widget import Widget

from rlplay.tui.widgets.braille import Braille
from rlplay.tui.widgets.gym_views import raw_observation
from rlplay.tui.widgets.palette import value_colours

MAX_WIDTH = 60  # cells: wider panels draw the same picture, not a finer one
HILL_ROWS = 4
SHADES = "·░▒▓█"  # the cost-to-go's level, low to high


def approx_view(scene: Any) -> Widget | None:
    """The view for the scene's world, if it is one of these."""
    env_id = getattr(scene.env, "id", "")
    if env_id.startswith("MountainCar"):
        return MountainCarView(id="approx")
    if env_id == "rlplay/RandomWalk1000-v0":
        return RandomWalkView(id="approx")
    if env_id == "rlplay/ShortCorridor-v0":
        return ShortCorridorView(id="approx")
    return None


def _text(canvas: Braille) -> Text:
    text = Text(no_wrap=True, overflow="crop")
    for r in range(canvas.height):
        for c in range(canvas.width):
            ch = canvas.cell(r, c)
            text.append(ch or " ", canvas.styles[r][c] if ch else "")
        text.append("\n")
    return text


def hill_rows(width: int) -> int:
    """The hill's height for its width: as flat as at 60 columns (4 rows), at most 10 rows."""
    return min(max(HILL_ROWS, round(width * HILL_ROWS / MAX_WIDTH)), 2 * HILL_ROWS + 2)


class _FixedView(Widget):
    # Each class states its own: a DEFAULT_CSS is scoped to the class that defines it.
    def _width(self) -> int:
        return max(20, min(self.size.width or MAX_WIDTH, MAX_WIDTH))


class MountainCarView(_FixedView):
    DEFAULT_CSS = "MountainCarView { width: 1fr; height: auto; }"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._state: tuple[float, float] | None = None
        self._surface: np.ndarray | None = None
        self._bounds: tuple | None = None
        self._episodes = 0

    def show(self, snap: Any) -> None:
        raw = raw_observation(snap)
        state = None if raw is None else (float(raw[0]), float(raw[1]))
        surface = snap.view.surface
        if state != self._state or surface is not self._surface:
            self._state, self._surface, self._bounds = state, surface, snap.view.surface_bounds
            self._episodes = snap.episodes
            self.refresh(layout=True)

    def render(self) -> Text:
        if self._state is None:
            return Text("no observation yet", style="dim")
        text = self._hill(max(20, self.size.width or MAX_WIDTH))  # the hill spans the panel
        if self._surface is not None and self._bounds is not None:
            text.append_text(self._heat_map())
        return text

    def _hill(self, width: int) -> Text:
        """The track in braille (gymnasium's height 0.45 sin(3x) + 0.55), the flag, the car on it."""
        rows = hill_rows(width)
        canvas = Braille(width, rows)
        lo, hi = -1.2, 0.6

        def dot(x: float) -> tuple[int, int]:
            height = 0.45 * math.sin(3 * x) + 0.55  # 0.1 … 1.0
            return round((x - lo) / (hi - lo) * (2 * width - 1)), round((1.0 - height) / 0.9 * (4 * rows - 1))

        for i in range(2 * width):
            canvas.dot(*dot(lo + (hi - lo) * i / (2 * width - 1)), "dim")
        x, v = self._state
        marks = {}
        for at, char, style in ((0.5, "⚑", "bold green"), (min(max(x, lo), hi), "█", "bold rgb(120,170,255)")):
            dx, dy = dot(at)
            marks[(max(dy // 4 - 1, 0), min(dx // 2, width - 1))] = (char, style)  # on the track, a row above it
        text = Text(no_wrap=True, overflow="crop")
        for r in range(rows):
            for c in range(width):
                if (r, c) in marks:
                    text.append(*marks[(r, c)])
                else:
                    ch = canvas.cell(r, c)
                    text.append(ch or " ", canvas.styles[r][c] if ch else "")
            text.append("\n")
        text.append(f"position {x:+.3f}   velocity {v:+.4f}   (the flag: 0.5)\n", "dim")
        return text

    def _heat_map(self) -> Text:
        """One cell per two surface rows (their mean), velocity up: a shade for the level, so the
        picture reads in plain text too, coloured green (cheap: near the goal) to red (far)."""
        rows, cols = self._surface.shape
        cost = self._surface[::-1].reshape(rows // 2, 2, cols).mean(axis=1)  # high velocity first
        (x_lo, v_lo), (x_hi, v_hi) = self._bounds
        low, high = float(cost.min()), float(cost.max())
        rgb = value_colours(-cost, -high, -low)  # the value scale reads −cost: low cost is green
        level = np.clip(((cost - low) / max(high - low, 1e-12) * (len(SHADES) - 1)).round(), 0, len(SHADES) - 1).astype(int)
        x, v = self._state
        mark = (round((v_hi - min(max(v, v_lo), v_hi)) / (v_hi - v_lo) * (rows // 2 - 1)),
                round((min(max(x, x_lo), x_hi) - x_lo) / (x_hi - x_lo) * (cols - 1)))
        text = Text(no_wrap=True, overflow="crop")
        text.append(f"cost-to-go −max q̂ after {self._episodes} episodes: {round(low)} {SHADES[0]!r} … {round(high)} {SHADES[-1]!r}\n", "bold")
        for line in range(rows // 2):
            text.append("v+ " if line == 0 else ("v− " if line == rows // 2 - 1 else "   "), "dim")
            for c in range(cols):
                if (line, c) == mark:
                    text.append("◆", "bold white")
                    continue
                r, g, b = rgb[line, c]
                text.append(SHADES[level[line, c]], f"rgb({r},{g},{b})")
            text.append("\n")
        text.append(f"   {x_lo:<6.1f}{'position':^{cols - 12}}{x_hi:>6.1f}   ◆ the car\n", "dim")
        return text


class RandomWalkView(_FixedView):
    DEFAULT_CSS = "RandomWalkView { width: 1fr; height: auto; }"

    ROWS = 6

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        from rlplay.core.envs import random_walk_1000 as rw

        self.true = rw.true_values()
        self._values: np.ndarray | None = None
        self._state: int | None = None

    def show(self, snap: Any) -> None:
        values = snap.view.values
        if values is not self._values or snap.obs != self._state:
            self._values, self._state = values, int(snap.obs)
            self.refresh(layout=True)

    def render(self) -> Text:
        if self._values is None:
            return Text("no estimate yet", style="dim")
        from rlplay.core.envs.random_walk_1000 import rms_error

        width = self._width()
        canvas = Braille(width, self.ROWS)
        n, dots_y = len(self.true), 4 * self.ROWS - 1
        picks = np.linspace(0, n - 1, 2 * width).round().astype(int)  # a fixed number of samples
        for series, style in ((self.true, "dim"), (self._values, "bold rgb(255,200,80)")):
            ys = np.clip((1.0 - series[picks]) / 2.0 * dots_y, 0, dots_y).round().astype(int)
            for i, y in enumerate(ys.tolist()):
                canvas.dot(i, y, style)
        text = _text(canvas)
        col = round(self._state / (n - 1) * (width - 1))
        text.append(" " * col + "▲\n", "bold")
        text.append(f"v̂ (yellow) and the true v (dim) over states 1 … 1000, −1 … +1; now in state {self._state + 1}\n")
        text.append(f"√VE against the true values: {rms_error(self._values):.4f}\n", "dim")
        return text


class ShortCorridorView(_FixedView):
    DEFAULT_CSS = "ShortCorridorView { width: 1fr; height: auto; }"

    ROWS = 5
    FLOOR = -100.0  # the value curve is cut here (it falls to −∞ at p = 0 and 1)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        from rlplay.core.envs import short_corridor as sc

        self.sc = sc
        self.best_p = sc.optimal_p()
        self._p: float | None = None
        self._curve: list[int] | None = None

    def show(self, snap: Any) -> None:
        probs = snap.view.current.get("probs")
        p = float(probs[-1]) if probs else None
        if p != self._p:
            self._p = p
            self.refresh(layout=True)

    def render(self) -> Text:
        sc = self.sc
        text = Text("S → ⇄ → · → G    (⇄: left and right switched; every cell looks the same)\n\n", "bold")
        if self._p is None:
            return text
        width = self._width()
        canvas = Braille(width, self.ROWS)
        dots_y = 4 * self.ROWS - 1
        def y(value: float) -> int:
            return round(min(max(value, self.FLOOR), 0.0) / self.FLOOR * dots_y)
        if self._curve is None or len(self._curve) != 2 * width:  # the value curve: once per width
            self._curve = [y(sc.policy_value((i + 0.5) / (2 * width))) for i in range(2 * width)]
        for i, dy in enumerate(self._curve):
            canvas.dot(i, dy, "dim")
        for p, style in ((self.best_p, "bold green"), (self._p, "bold rgb(255,200,80)")):
            x = round(p * (2 * width - 1))
            for yy in range(y(sc.policy_value(p)) - 1, y(sc.policy_value(p)) + 2):
                canvas.dot(x, yy, style)
        text.append_text(_text(canvas))
        text.append(f"π(right) {self._p:.3f}: worth {sc.policy_value(self._p):.2f} (exact)   "
                    f"best {self.best_p:.3f}: {sc.policy_value(self.best_p):.2f}\n")
        text.append("the value of every p from 0 to 1 (dim), cut at −100\n", "dim")
        return text
