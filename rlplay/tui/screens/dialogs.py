"""Small modal screens: help, a file path prompt (save, load), the scene picker, a race's opponent."""

from __future__ import annotations

from typing import Iterable

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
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
    "Edit ε, γ, α or the learning rate while it trains: type digits and press enter, or nudge a "
    "field with [ and ] (or up/down); escape leaves the field. ctrl+p opens the command palette, "
    "themes included."
)


class HelpScreen(ModalScreen[None]):
    BINDINGS = [Binding("escape,question_mark,q", "dismiss", "close")]

    def __init__(self, keys: Iterable[tuple[str, str]], text: str = HELP, title: str = "rlplay: keys") -> None:
        super().__init__()
        self.keys = list(keys)
        self.text, self.title_text = text, title

    def compose(self) -> ComposeResult:
        table = Text()
        half = (len(self.keys) + 1) // 2
        width = max(len(description) for _, description in self.keys) + 2  # two columns as narrow as they can be
        for left, right in zip(self.keys[:half], self.keys[half:] + [("", "")]):
            for key, description in (left, right):
                table.append(f"{key:>8}  ", "bold")
                table.append(f"{description:<{width}}")
            table.append("\n")
        with Vertical(id="help-box", classes="dialog"):
            yield Label(self.title_text, classes="dialog-title")
            yield Static(table)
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
            options = [Option(Text.assemble((f"{name:<14}", "bold"), title), id=name) for name, title in self.scenes]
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
