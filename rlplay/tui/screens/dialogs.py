"""Small modal screens: help, a file path prompt (save, load), the scene picker, a race's opponent."""

from __future__ import annotations

import textwrap
from typing import Iterable

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widget import Widget
from textual.widgets import Input, Label, OptionList, Select, Static
from textual.widgets.option_list import Option

HELP = (
    "Press space and watch the agent learn: each cell is tinted by its value (red low, green high) "
    "and shows its greedy action as an arrow. The plot shows episode returns with their moving "
    "average; magenta dots (●) are greedy evaluations, the agent playing without exploring. The "
    "green line is the exact optimum (o: where the policy is not optimal yet), the cyan one the "
    "scene's solved level, orange lines mark hyperparameter changes. With b (keep "
    "best) on, s saves the agent of the best dot; the status bar says what s saves.\n\n"
    "Step by hand with n (one transition) or e (one episode) to see exactly which update was made. "
    "Edit ε, γ, α or the learning rate while it trains: type a number (1e-3 too) and press enter, "
    "or nudge a field with [ and ] (or up/down); enter toggles a true/false setting; escape leaves "
    "the field. ctrl+p opens the command palette, themes included."
)


class KeyTable(Widget):
    """Keys and what they do in two columns (one where too narrow); a description too long for
    its column goes on below in its own column, never into the other one."""

    DEFAULT_CSS = """
    KeyTable { height: auto; }
    """

    GAP = 3

    def __init__(self, keys: Iterable[tuple[str, str]], **kwargs) -> None:
        super().__init__(**kwargs)
        self.keys = list(keys)
        self.key_width = max((len(k) for k, _ in self.keys), default=0)

    def _layout(self, width: int) -> list[tuple[list[tuple[str, str]], int]]:
        """The columns, each with the width its descriptions get."""
        half = (len(self.keys) + 1) // 2
        left, right = self.keys[:half], self.keys[half:]
        need = [max((len(d) for _, d in column), default=0) for column in (left, right)]
        room = width - self.GAP - 2 * (self.key_width + 2)
        if room < 24:
            return [(self.keys, max(width - self.key_width - 2, 8))]
        if sum(need) <= room:
            return [(left, need[0]), (right, room - need[0])]
        first = min(need[0], max(room - need[1], room // 2))  # the longer column gives way first
        return [(left, first), (right, room - first)]

    def _lines(self, width: int) -> list[Text]:
        columns = self._layout(width)
        cells = [[self._cell(key, description, room) for key, description in column] for column, room in columns]
        lines: list[Text] = []
        for row in range(len(cells[0])):
            parts = [column[row] if row < len(column) else [] for column in cells]
            for i in range(max(len(part) for part in parts)):
                line = Text(no_wrap=True, overflow="ellipsis")
                for c, part in enumerate(parts):
                    if c:
                        line.append(" " * self.GAP)
                    room = columns[c][1] + self.key_width + 2
                    line.append_text(part[i] if i < len(part) else Text(" " * room))
                lines.append(line)
        return lines

    def _cell(self, key: str, description: str, room: int) -> list[Text]:
        wrapped = textwrap.wrap(description, room) or [""]
        first = Text.assemble((f"{key:>{self.key_width}}  ", "bold"), wrapped[0].ljust(room))
        indent = " " * (self.key_width + 2)
        return [first] + [Text(indent + more.ljust(room)) for more in wrapped[1:]]

    def get_content_height(self, container, viewport, width: int) -> int:
        return len(self._lines(width))

    def render(self) -> Text:
        return Text("\n", no_wrap=True).join(self._lines(self.size.width))


class HelpScreen(ModalScreen[None]):
    BINDINGS = [Binding("escape,question_mark,q", "dismiss", "close")]

    def __init__(self, keys: Iterable[tuple[str, str]], text: str = HELP, title: str = "rlplay: keys",
                 algo: str = "", update_rule: str = "") -> None:
        super().__init__()
        self.keys = list(keys)
        self.text, self.title_text = text, title
        self.algo, self.update_rule = algo, update_rule

    def compose(self) -> ComposeResult:
        with Vertical(id="help-box", classes="dialog"):
            yield Label(self.title_text, classes="dialog-title")
            if self.update_rule:
                yield Static(Text.assemble((f"{self.algo}  ", "bold"), self.update_rule), id="help-rule")
            yield KeyTable(self.keys)
            yield Static(self.text, id="help-text", markup=False)
            yield Label("escape closes", classes="dialog-hint")


class PathPrompt(ModalScreen[str | None]):
    """Ask for a file path; enter returns it, escape returns None."""

    BINDINGS = [Binding("escape", "dismiss(None)", "cancel")]

    def __init__(self, title: str, default: str) -> None:
        super().__init__()
        self.title_text, self.default = title, default

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.title_text, classes="dialog-title")
            yield Input(self.default, id="path")
            yield Label("enter to confirm · escape to cancel", classes="dialog-hint")

    @on(Input.Submitted, "#path")
    def _done(self, event: Input.Submitted) -> None:
        self.dismiss(event.value.strip() or None)


class ScenePicker(ModalScreen[str | None]):
    """Choose a bundled scene, or type the path of a scene file."""

    BINDINGS = [Binding("escape", "dismiss(None)", "cancel")]

    def __init__(self, scenes: list[tuple[str, str]], current: str) -> None:
        super().__init__()
        self.scenes, self.current = scenes, current

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label("Change scene", classes="dialog-title")
            # The name column as wide as the longest name: a name never runs into its title.
            width = max((len(name) for name, _ in self.scenes), default=0) + 2
            options = [Option(Text.assemble((f"{name:<{width}}", "bold"), title), id=name) for name, title in self.scenes]
            yield OptionList(*options, id="scenes")
            yield Input(placeholder="or a scene file: path/to/scene.toml", id="scene-path")
            yield Label("enter to open · escape to cancel", classes="dialog-hint")

    def on_mount(self) -> None:
        options = self.query_one(OptionList)
        names = [name for name, _ in self.scenes]
        if self.current in names:
            options.highlighted = names.index(self.current)
        options.focus()

    @on(OptionList.OptionSelected, "#scenes")
    def _picked(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(event.option.id)

    @on(Input.Submitted, "#scene-path")
    def _typed(self, event: Input.Submitted) -> None:
        self.dismiss(event.value.strip() or None)


class RaceDialog(ModalScreen["tuple[str, str, str] | None"]):
    """Race the current agent against another algorithm or settings: (algo, settings, seeds)."""

    BINDINGS = [Binding("escape", "dismiss(None)", "cancel")]

    def __init__(self, algo: str, algorithms: list[str]) -> None:
        super().__init__()
        self.algo, self.algorithms = algo, algorithms

    def compose(self) -> ComposeResult:
        other = next((a for a in self.algorithms if a != self.algo), self.algo)
        with Vertical(classes="dialog"):
            yield Label(f"Race {self.algo} (its settings now) against", classes="dialog-title")
            yield Select([(a, a) for a in self.algorithms], value=other, allow_blank=False, id="race-algo")
            yield Label("with these settings (optional):", classes="dialog-hint")
            yield Input(placeholder="e.g. alpha=0.1 epsilon=0.05", id="race-settings")
            yield Label("on the seeds (a count, 0-9 or 3,5,8), both from scratch:", classes="dialog-hint")
            yield Input("0-4", placeholder="e.g. 5, 0-9 or 3,5,8", id="race-seeds")
            yield Label("enter starts · escape cancels", classes="dialog-hint")

    def on_mount(self) -> None:
        self.query_one("#race-settings", Input).focus()

    @on(Input.Submitted)
    def _done(self, event: Input.Submitted) -> None:
        algo = self.query_one("#race-algo", Select).value
        self.dismiss((str(algo), self.query_one("#race-settings", Input).value,
                      self.query_one("#race-seeds", Input).value))
