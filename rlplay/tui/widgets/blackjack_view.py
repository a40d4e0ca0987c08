"""Blackjack as Sutton & Barto's Figure 5.2 draws it: the greedy policy as a map of the player's
sum (12–21, up the side) by the dealer's card (A–10, across), one panel with a usable ace and one
without, the hand in play marked.

It draws what a snapshot carries (the agent view's greedy actions, or its Q-table, and the
observation) through the env's codec (state index ↔ parts): the trainer's env is never read.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rich.text import Text
from textual.widget import Widget

from rlplay.core.envs.labels import tuple_text

SUMS = range(21, 11, -1)  # the figure's rows, top to bottom
DEALER = range(1, 11)  # its columns: A, 2, ..., 10
STICK, HIT = 0, 1  # gymnasium's Blackjack actions
GLYPH = {STICK: "S", HIT: "H"}
STICK_STYLE, HIT_STYLE, UNKNOWN_STYLE = "bold rgb(90,200,110)", "rgb(120,150,255)", "dim"
PANELS = ((1, "usable ace"), (0, "no usable ace"))
LEGEND_FROM = 30  # rows of the screen from which the legend line is shown


def decision_states(codec: Any) -> np.ndarray:
    """The state indices of the map's 200 cells (the ones the figure shows), usable ace first."""
    return np.array([codec.index((player, dealer, ace)) for ace, _ in PANELS for player in SUMS for dealer in DEALER])


def policy_map(view: Any, codec: Any) -> dict[tuple[int, int, int], int | None]:
    """(player sum, dealer card, usable ace) → the greedy action there (the agent's own greedy
    actions where the view has them, else the Q-table's argmax), None where there is none yet."""
    q, greedy = view.q_table, view.greedy
    out: dict[tuple[int, int, int], int | None] = {}
    for ace, _ in PANELS:
        for player in SUMS:
            for dealer in DEALER:
                s = codec.index((player, dealer, ace))
                # None: a row not copied (NaN) or a tie (no preference yet: the agent's pick is only its tie-break)
                known = q is None or bool(np.all(np.isfinite(q[s]))) and np.count_nonzero(q[s] == q[s].max()) == 1
                out[(player, dealer, ace)] = None if not known else int(greedy[s] if greedy is not None else np.argmax(q[s]))
    return out


class BlackjackView(Widget):
    """The two policy maps side by side (cells two wide where there is room), S stick, H hit."""

    DEFAULT_CSS = """
    BlackjackView { width: 1fr; height: auto; }
    """

    def __init__(self, env_id: str, codec: Any, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.codec = codec
        self.describe, self.brief = tuple_text(env_id, codec), tuple_text(env_id, codec, short=True)
        self.states = decision_states(codec)  # always copied for this view while training (see MainScreen._watch)
        self._snap: Any = None
        self._legend = True

    def show(self, snap: Any) -> None:
        if self._snap is None or snap.version != self._snap.version:
            self._snap = snap
            self.refresh(layout=True)

    def get_content_height(self, container: Any, viewport: Any, width: int) -> int:
        # A short screen (80×24): no legend line, so the map fits its panel whole.
        self._legend = viewport.height >= LEGEND_FROM
        return len(SUMS) + 2 + self._legend

    def render(self) -> Text:
        snap = self._snap
        view = None if snap is None else snap.view
        if view is None or (view.q_table is None and view.greedy is None):
            return Text("no policy yet", style="dim")
        cells = policy_map(view, self.codec)
        hand = self.codec.parts(snap.obs) if snap.obs is not None else None
        width = self.size.width
        cell = next((c for c in (3, 2) if width >= 2 * (3 + c * len(DEALER)) + 3), 1)
        gap = "   "
        text = Text(no_wrap=True, overflow="crop")
        text.append(gap.join(f"   {name:<{cell * len(DEALER)}}" for _, name in PANELS) + "\n", "bold")
        for player in SUMS:
            for k, (ace, _) in enumerate(PANELS):
                text.append((gap if k else "") + f"{player:>2} ", "dim")
                for dealer in DEALER:
                    action = cells[(player, dealer, ace)]
                    glyph = "·" if action is None else GLYPH[action]
                    style = UNKNOWN_STYLE if action is None else STICK_STYLE if action == STICK else HIT_STYLE
                    if hand is not None and tuple(hand) == (player, dealer, ace):
                        style += " reverse"
                    text.append(glyph.rjust(cell), style)
            text.append("\n")
        cards = "".join(("A" if d == 1 else "T" if d == 10 and cell < 3 else str(d)).rjust(cell) for d in DEALER)
        text.append(gap.join(f"   {cards}" for _ in PANELS), "dim")
        if not self._legend:
            return text
        text.append("\n").append("S", STICK_STYLE).append(" stick  ", "dim").append("H", HIT_STYLE).append(" hit  ", "dim")
        text.append("·", UNKNOWN_STYLE).append(" tie", "dim")
        if snap.obs is not None:  # the hand in play, marked on the map where it is one of its cells
            text.append("  ").append("▮" if hand is not None and hand[0] in SUMS else " ", "reverse")
            text.append(" now ", "dim").append((self.describe if cell > 1 else self.brief)(snap.obs), "bold")
        return text
