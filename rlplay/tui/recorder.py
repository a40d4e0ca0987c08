"""Episodes drawn as the playground draws them, for ``rlplay record``: the same world views, headless.

A small Textual app holds the world's view (the grid with values, arrows and trail, CartPole's
pole, ...) under a line saying the episode, step and return. It runs headless at the asked size;
each greedy step is shown, and the screen Textual composes is read back as styled runs
(:data:`rlplay.core.run.recording.Screen`) for the cast or the GIF.
"""

from __future__ import annotations

import asyncio
from typing import Any, Iterable

from rich.console import Console
from rich.segment import Segment
from textual.app import App, ComposeResult
from textual.containers import Vertical
from textual.widgets import Static

from rlplay.core.envs.gridworld import GridWorld
from rlplay.core.run.recording import RGB, Screen, Step
from rlplay.core.run.session import Session
from rlplay.tui.widgets.grid_view import GridView
from rlplay.tui.widgets.world_views import gym_view


class RecordApp(App):
    CSS = """
    Screen { layout: vertical; }
    #caption { height: 1; padding: 0 1; }
    #world { height: 1fr; padding: 0 1; }
    """

    def __init__(self, session: Session) -> None:
        super().__init__()
        self.session = session

    def compose(self) -> ComposeResult:
        env = self.session.env
        yield Static(id="caption")
        self.view = GridView(env) if isinstance(env, GridWorld) else gym_view(self.session.scene, env)
        with Vertical(id="world"):
            yield self.view

    def show(self, step: Step) -> None:
        s = self.session
        self.query_one("#caption", Static).update(
            f"episode {step.episode} · step {step.step} · return {step.ret:g} · {s.algo} (greedy) · {s.scene.title}")
        self.view.show(step.snapshot)

def screen_runs(app: App) -> Screen:
    """The app's composed screen (what ``export_screenshot`` draws), as runs of (text, fg, bg, bold)."""
    width, height = app.size
    console = Console(width=width, height=height, color_system="truecolor", force_terminal=True, record=False)
    update = app.screen._compositor.render_update(full=True)
    lines = Segment.split_and_crop_lines(console.render(update, console.options), width, pad=True)
    screen: Screen = []
    for line in list(lines)[:height]:
        runs = []
        for segment in line:
            text = segment.text.replace("\n", "")
            if segment.control or not text:
                continue
            style = segment.style
            runs.append((text, _rgb(style.color if style else None),
                         _rgb(style.bgcolor if style else None), bool(style and style.bold)))
        screen.append(runs)
    return screen


def _rgb(colour: Any) -> RGB | None:
    if colour is None or colour.is_default:
        return None
    triplet = colour.get_truecolor()
    return (triplet.red, triplet.green, triplet.blue)


def record_screens(session: Session, steps: Iterable[Step], size: tuple[int, int]) -> list[Screen]:
    """Every step drawn at ``size`` (columns, rows) by the playground's views."""
    async def draw() -> list[Screen]:
        app = RecordApp(session)
        screens: list[Screen] = []
        async with app.run_test(size=size) as pilot:
            for step in steps:
                app.show(step)
                await pilot.pause()
                screens.append(screen_runs(app))
        return screens

    return asyncio.run(draw())
