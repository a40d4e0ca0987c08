"""The footer: a screen's keys in one line, each clickable, the command palette at the right.

One widget drawing one line, where Textual's Footer mounts a widget per key and rebuilds them as
bindings change: the app's start-up pays for that many times over (the first frame waits on it).
Keys are shown in the order of the screen's BINDINGS, cut at the right where the width ends:
the ones a newcomer needs first go first.
"""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.actions import parse as parse_action
from textual.binding import Binding
from textual.events import Click
from textual.widget import Widget

GAP = "  "


class KeyBar(Widget):
    COMPONENT_CLASSES = {"key-bar--key"}
    DEFAULT_CSS = """
    KeyBar { dock: bottom; height: 1; color: $footer-foreground; background: $footer-background; }
    KeyBar > .key-bar--key { color: $footer-key-foreground; text-style: bold; }
    """

    def __init__(self, bindings: list[Binding], **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.bindings = [b for b in bindings if b.show]
        self._spans: list[tuple[int, int, str]] = []

    def on_mount(self) -> None:
        # A key the screen's check_action hides (or disables) comes and goes with the session.
        self.screen.bindings_updated_signal.subscribe(self, lambda _screen: self.refresh())

    def _shown(self, binding: Binding) -> bool | None:
        """As the screen's check_action says: True shown, None shown disabled, False hidden."""
        _namespace, name, parameters = parse_action(binding.action)
        return self.screen.check_action(name, parameters)

    def _item(self, key: str, description: str, enabled: bool = True) -> Text:
        item = Text(style="" if enabled else "dim")
        item.append(key, self.get_component_rich_style("key-bar--key"))
        item.append(f" {description}")
        return item

    def render(self) -> Text:
        app = self.app
        palette = self._item("^p", "palette")
        room = self.size.width - palette.cell_len - 2
        line = Text(no_wrap=True, overflow="crop", end="")
        line.append(" ")
        self._spans = []  # (first column, last column + 1, action) of each key shown, for clicks
        for binding in self.bindings:
            shown = self._shown(binding)
            if shown is False:
                continue
            key = app.get_key_display(Binding(binding.key.split(",")[0], binding.action))
            item = self._item(key, binding.description, shown is not None)
            if line.cell_len + item.cell_len > room:
                break
            self._spans.append((line.cell_len, line.cell_len + item.cell_len, f"screen.{binding.action}"))
            line.append_text(item)
            line.append(GAP)
        line.append(" " * max(self.size.width - line.cell_len - palette.cell_len - 1, 0))
        self._spans.append((line.cell_len, line.cell_len + palette.cell_len, "app.command_palette"))
        line.append_text(palette)
        return line

    async def on_click(self, event: Click) -> None:
        for start, end, action in self._spans:
            if start <= event.x < end:
                await self.run_action(action)
                return
