"""The challenge panel: a scene's challenge targets, met or not, as you change γ, slip and the step reward.

Each change is checked on a thread of its own (the exact optimum of a small world takes
milliseconds; the UI thread never waits for it) with :func:`rlplay.core.challenge.check.check`,
planning targets only; the optimal path is handed to the grid to draw. Met targets are recorded
in the user's data folder, as ``rlplay challenge`` records them.
"""

from __future__ import annotations

from typing import Any, Callable

from rich.text import Text
from textual import on, work
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.widgets import Input, Label, Static

from rlplay.core.errors import RlplayError
from rlplay.tui.widgets.agent_panel import HyperInput, show_value

PLANNING_SETTINGS = {"gamma": "γ", "slip": "slip", "step_reward": "step reward"}


class SettingInput(HyperInput):
    """A number field for one of the challenge's settings (HyperInput's keys, no hyperparameter spec)."""

    def __init__(self, name: str, value: float) -> None:
        Input.__init__(self, show_value(value), restrict=r"[0-9.eE+-]*", compact=True, id=f"ch-{name}",
                       select_on_focus=True)
        self.param = name


class ChallengePanel(Vertical):
    DEFAULT_CSS = """
    ChallengePanel { height: auto; border: round $primary; }
    ChallengePanel Horizontal { height: 1; }
    ChallengePanel Label { width: 13; }
    ChallengePanel SettingInput { width: 12; }
    """

    def __init__(self, scene: Any, draw_path: Callable[[tuple[int, ...]], None], **kwargs: Any) -> None:
        super().__init__(**kwargs)
        from rlplay.core.challenge.check import scene_settings

        self.scene, self.draw_path = scene, draw_path
        self.settings = {k: v for k, v in scene_settings(scene).items() if k in PLANNING_SETTINGS}
        self.border_title = "Challenge"

    def compose(self) -> ComposeResult:
        for name, label in PLANNING_SETTINGS.items():
            with Horizontal():
                yield Label(label)
                yield SettingInput(name, self.settings[name])
        yield Static(id="ch-targets")

    def on_mount(self) -> None:
        self.recheck()

    @on(HyperInput.Submitted)
    def _typed(self, event: HyperInput.Submitted) -> None:
        event.stop()
        try:
            self.settings[event.input.param] = float(event.value)
        except ValueError:
            self.notify(f"{event.input.param}: expected a number, got {event.value!r}", severity="error", timeout=4)
            return
        self.recheck()

    @work(thread=True, exclusive=True)
    def recheck(self) -> None:
        from rlplay.core.challenge.check import check
        from rlplay.core.challenge.progress import record_met

        try:
            result = check(self.scene, dict(self.settings), learning=False)
        except RlplayError as exc:
            self.app.call_from_thread(self.notify, str(exc), severity="error", timeout=4)
            return
        met = [t.target.name for t in result.targets if result.met(t.target.name)]
        if met and self.scene.source == self.scene.name:  # a bundled scene: its progress is kept
            record_met(self.scene.name, met)
        self.app.call_from_thread(self._show, result)

    def _show(self, result: Any) -> None:
        text = Text()
        if result.rule:
            text.append(f"not allowed: {result.rule}\n", "yellow")
        for t in result.targets:
            ok = result.met(t.target.name)
            text.append("✔ met " if ok else "✘ not ", "bold green" if ok else "bold red")
            text.append(f"{t.target.name}: {t.target.text}\n")
            text.append(f"   {t.why}\n", "dim")
        self.query_one("#ch-targets", Static).update(text)
        paths = [p for t in result.targets for p in t.paths]
        self.draw_path(paths[0] if paths else ())
