"""One line: running or paused, episode, steps, last return, mean of the last 100, ε, steps/s."""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from rlplay.tui.widgets.palette import fmt


def speed_label(rate: float | None) -> str:
    return "max" if rate is None else f"{rate:g}/s"


class StatusBar(Widget):
    DEFAULT_CSS = """
    StatusBar { height: 1; background: $panel; color: $text; }
    """

    running: reactive[bool] = reactive(False)
    speed: reactive[float | None] = reactive(None)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._fields: tuple = ()

    def show(self, snap: Any) -> None:
        fields = (snap.episodes, snap.steps, snap.last_return, snap.mean_return_100, snap.epsilon,
                  round(snap.steps_per_second) if self.running else None)
        if fields != self._fields:
            self._fields = fields
            self.refresh()

    def render(self) -> Text:
        if not self._fields:
            return Text("")
        episodes, steps, last, mean, epsilon, rate = self._fields
        text = Text(no_wrap=True, overflow="ellipsis")
        if self.running:
            text.append(" ▶ running ", "bold black on rgb(90,200,110)")
        else:
            text.append(" ‖ paused  ", "bold black on rgb(240,200,90)")
        parts = [
            ("Episode", f"{episodes:,}"), ("Steps", f"{steps:,}"), ("last", fmt(last)),
            ("mean100", fmt(mean)), ("ε", fmt(epsilon) if epsilon is not None else "–"),
            ("steps/s", f"{rate:,}" if rate is not None else "–"), ("speed", speed_label(self.speed)),
        ]
        for name, value in parts:
            text.append(f"  {name} " if name != "Episode" else f" {name} ", "dim")
            text.append(value, "bold")
        return text
