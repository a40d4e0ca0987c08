"""The agent's own code raised: its traceback, the user's file and line first, and the transition.

Shown at the bottom of the playground while the step it raised in waits to be done again; the
app goes on. After a fix and a save (the class reloads), ``n`` retries that step.
"""

from __future__ import annotations

from typing import Any, Callable

from rich.text import Text
from textual.app import App
from textual.containers import VerticalScroll
from textual.widgets import Static

from rlplay.core.run.user_code import AgentRaised
from rlplay.tui.widgets.inspector import StepInspector

MAX_LINES = 40


class AgentErrorPanel(VerticalScroll):
    DEFAULT_CSS = """
    AgentErrorPanel { dock: bottom; height: auto; max-height: 12; border: round $error; padding: 0 1;
                      background: $surface; margin-bottom: 1; }
    """

    def __init__(self, error: AgentRaised, state: Callable[[Any], str] = str, action: Callable[[int], str] = str,
                 **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.error, self.state, self.action = error, state, action
        self.border_title = f"Your agent raised in {error.call}()"
        self.border_subtitle = "fix it and save: n retries this step"

    def compose(self):
        e = self.error
        text = Text()
        if e.lines:
            text.append(e.lines[0] + "\n", "bold")
        text.append(f"{type(e.error).__name__}: {e.error}\n", "bold red")
        if e.transition is not None:
            t = e.transition
            text.append(f"handling s {self.state(t.obs)}  a {self.action(t.action)}  r {t.reward:g}  "
                        f"s′ {self.state(t.next_obs)}  terminated={t.terminated} truncated={t.truncated}\n", "dim")
        for line in e.lines[1:MAX_LINES]:
            text.append(line + "\n", "dim")
        yield Static(text)


def show_agent_error(app: App, error: AgentRaised) -> None:
    """Show ``error`` on the playground screen, in place of any earlier one."""
    clear_agent_error(app)
    screen = getattr(app, "main", None)
    if screen is not None and screen.is_mounted:
        inspector = next(iter(screen.query(StepInspector)), None)  # its labels: "2,1", not 25
        if inspector is None:
            screen.mount(AgentErrorPanel(error))
        else:
            screen.mount(AgentErrorPanel(error, inspector.state_label, inspector.action_label))


def clear_agent_error(app: App) -> None:
    screen = getattr(app, "main", None)
    if screen is not None:
        for panel in screen.query(AgentErrorPanel):
            panel.remove()
