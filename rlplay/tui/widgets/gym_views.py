"""Views of gymnasium worlds: CartPole drawn from its observation (track, cart, pole at its real
angle), the ANSI picture of toy-text envs (Taxi, ...), a Tuple observation by its parts
(Blackjack's "player 14 · dealer 10 · usable ace"), and labelled numbers for anything else."""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from rich.text import Text
from textual.widget import Widget

from rlplay.core.envs.labels import tuple_text
from rlplay.tui.widgets.braille import Braille
from rlplay.tui.widgets.sizing import ASPECT, GROW_SHARE, panel_room
from rlplay.tui.widgets.palette import fmt

X_LIMIT = 2.4  # CartPole ends when |x| passes this
THETA_LIMIT = math.radians(12)  # or when |θ| passes this
POLE_CELLS = 7  # pole length in rows (a cell is about twice as tall as it is wide)
SMALL_POLE_CELLS = 4  # in terminals under 30 rows, and at least
CART_LENGTH = 0.4  # metres, as gymnasium draws it (the pole is 1 m, the track 4.8 m)


def raw_observation(snap: Any) -> np.ndarray | None:
    """The env's real observation: the discretiser's input for tabular agents, else obs itself."""
    raw = snap.raw_obs
    if raw is None and isinstance(snap.obs, np.ndarray):
        raw = snap.obs
    return None if raw is None else np.asarray(raw, dtype=np.float64)


class CartPoleView(Widget):
    """The cart on its track and the pole at its angle, drawn to the panel's size."""

    DEFAULT_CSS = """
    CartPoleView { width: 1fr; height: auto; }
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._obs: tuple[float, ...] | None = None

    def show(self, snap: Any) -> None:
        raw = raw_observation(snap)
        obs = None if raw is None else tuple(float(v) for v in raw[:4])
        if obs != self._obs:
            self._obs = obs
            self.refresh()

    def _shape(self) -> tuple[int, int, int]:
        """(pole rows, cart rows, cart width) in proportion to the panel's width, as gymnasium draws
        it (a 1 m pole, a 0.4 m cart on a 4.8 m track), the pole kept within the panel's height."""
        per_metre = (max(self.size.width, 20) - 5) / (2 * X_LIMIT)
        room = panel_room(self, GROW_SHARE)[1]
        if room is None:  # no panel to fit: as tall as the terminal allows
            pole = POLE_CELLS if self.app.size.height >= 30 else SMALL_POLE_CELLS
        else:  # the pole, the cart (a quarter of it), the track, a margin and the numbers fit
            pole = max(SMALL_POLE_CELLS, min(round(per_metre / ASPECT), (room - 3) * 4 // 5))
        cart_rows = max(1, pole // 4)  # 0.24 m high: a quarter of the pole
        return pole, cart_rows, max(5, round(CART_LENGTH * per_metre) | 1)

    def get_content_height(self, container, viewport, width: int) -> int:
        pole, cart_rows, _ = self._shape()
        return pole + cart_rows + 3

    def render(self) -> Text:
        width = max(self.size.width, 20)
        pole_cells, cart_rows, cart_width = self._shape()
        height = pole_cells + cart_rows + 2  # pole rows, cart rows, track row, margin
        canvas = [[" "] * width for _ in range(height)]
        styles: dict[tuple[int, int], str] = {}
        if self._obs is None:
            return Text("no observation yet", style="dim")
        x, x_dot, theta, theta_dot = self._obs
        track_row, cart_top = height - 1, height - 1 - cart_rows
        for c in range(width):
            canvas[track_row][c] = "─"
        # Track ends (|x| = 2.4) marked; the cart's centre is placed proportionally between them.
        left, right = 2, width - 3
        canvas[track_row][left], canvas[track_row][right] = "┴", "┴"
        centre = round(left + (min(max(x, -X_LIMIT), X_LIMIT) + X_LIMIT) / (2 * X_LIMIT) * (right - left))
        for r in range(cart_top, track_row):
            for c in range(centre - cart_width // 2, centre + cart_width // 2 + 1):
                if 0 <= c < width:
                    canvas[r][c] = "█"
                    styles[(r, c)] = "bold rgb(120,170,255)"
        # The pole in braille, from the cart's top at its angle θ (positive leans right), over dotted
        # lines at ±12°, where the episode ends (as it does when the cart passes a ┴).
        pole = Braille(width, cart_top)
        pivot_x, pivot_y, length = 2 * centre + 0.5, 4 * cart_top - 1, 4 * pole_cells - 1
        for side in (-1, 1):
            pole.ray(pivot_x, pivot_y, side * THETA_LIMIT, length, "red", every=3)
        for dx in (-0.5, 0.5):  # two dots wide: the centre cell's column when upright
            pole.ray(pivot_x + dx, pivot_y, theta, length, "bold rgb(255,200,80)")
        for r in range(cart_top):
            for c in range(width):
                if (ch := pole.cell(r, c)) is not None:
                    canvas[r][c], styles[(r, c)] = ch, pole.styles[r][c]
        limits = "ends: |θ| > 12° ⋰ or |x| > 2.4 ┴"
        if len(limits) + 2 <= width:
            for i, ch in enumerate(limits):
                if canvas[0][i + 1] == " ":
                    canvas[0][i + 1], styles[(0, i + 1)] = ch, "dim"
        text = Text(no_wrap=True, overflow="crop")
        for r, line in enumerate(canvas):
            for c, ch in enumerate(line):
                text.append(ch, styles.get((r, c), "dim" if r == track_row else ""))
            text.append("\n")
        gap = "   " if width >= 50 else " "
        text.append(gap.join((f"x {x:+.3f}", f"ẋ {x_dot:+.3f}", f"θ {math.degrees(theta):+.2f}°", f"θ̇ {theta_dot:+.3f}")))
        return text


class AnsiView(Widget):
    """A toy-text env's own ANSI picture, drawn by a private copy of the env set to each state.

    The copy lives in the UI thread and only renders: the trainer's env is never touched.
    """

    DEFAULT_CSS = """
    AnsiView { width: auto; height: auto; }
    """

    def __init__(self, env: Any, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.env = env
        self._obs: Any = None
        self._picture = Text()

    @staticmethod
    def make(scene: Any) -> Any | None:
        """A render-only copy of the scene's env, if it has an ANSI picture of a discrete state."""
        import gymnasium as gym

        spec = scene.env
        try:
            from gymnasium.envs.registration import load_env_creator

            creator = load_env_creator(gym.spec(spec.id).entry_point)
            if "ansi" not in getattr(creator, "metadata", {}).get("render_modes", ()):
                return None
            env = gym.make(spec.id, render_mode="ansi", **dict(spec.kwargs))
        except Exception:  # no ANSI picture to be had: the caller falls back to numbers
            return None
        env.reset(seed=0)
        if not isinstance(env.observation_space, gym.spaces.Discrete) or not hasattr(env.unwrapped, "s"):
            env.close()
            return None
        return env

    def show(self, snap: Any) -> None:
        if snap.obs == self._obs:
            return
        self._obs = snap.obs
        self.env.unwrapped.s = int(snap.obs)
        old = (self._picture.cell_len, len(self._picture.plain.splitlines()))
        self._picture = Text.from_ansi(str(self.env.render()).rstrip("\n"))
        self.refresh(layout=old != (self._picture.cell_len, len(self._picture.plain.splitlines())))

    def render(self) -> Text:
        return self._picture


class ObservationView(Widget):
    """An observation as labelled numbers (envs without a drawing of their own)."""

    DEFAULT_CSS = """
    ObservationView { width: 1fr; height: auto; }
    """

    def __init__(self, labels: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.labels = tuple(labels)
        self._obs: tuple | None = None

    def show(self, snap: Any) -> None:
        raw = raw_observation(snap)
        obs = tuple(np.ravel(raw).tolist()) if raw is not None else (snap.obs,)
        if obs != self._obs:
            self._obs = obs
            self.refresh(layout=True)

    def render(self) -> Text:
        text = Text()
        for i, value in enumerate(self._obs or ()):
            label = self.labels[i] if i < len(self.labels) else f"obs[{i}]"
            text.append(f"{label:>10} ", "dim")
            text.append((fmt(float(value), 10) if isinstance(value, (int, float)) else str(value)) + "\n")
        return text


class TupleStateView(Widget):
    """The state of a Tuple-observation env (flattened for tabular agents), by its parts."""

    DEFAULT_CSS = """
    TupleStateView { width: 1fr; height: auto; }
    """

    def __init__(self, env_id: str, codec: Any, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.describe = tuple_text(env_id, codec)
        self._obs: Any = None

    def show(self, snap: Any) -> None:
        if snap.obs != self._obs:
            self._obs = snap.obs
            self.refresh(layout=True)

    def render(self) -> Text:
        if self._obs is None:
            return Text("no observation yet", style="dim")
        return Text(self.describe(self._obs), style="bold")
