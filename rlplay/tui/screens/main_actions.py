"""The main screen's actions: what each of its keys does (the keys themselves: main_keys.py).

A mixin of :class:`rlplay.tui.screens.main.MainScreen`, which gives it the session, the app's
controls (``rl_app``) and ``poll``: each action asks the app, and the screen redraws from the
next snapshot.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

from rlplay.tui.human_play import toggle_play
from rlplay.tui.widgets.grid_view import OPTIMUM_MODES, GridView
from rlplay.tui.widgets.internals_panel import place_internals

if TYPE_CHECKING:
    from rlplay.core.run.snapshot import Snapshot

SHORT_ROWS = 30  # below this many rows the internals panel (i) takes the inspector's place too


class MainActions:
    """The main screen's ``action_*`` methods."""

    rl_app: Any
    session: Any
    optimum_mode: str
    path_note: str
    last_action_at: float

    def _acted(self) -> None:
        self.last_action_at = time.perf_counter()

    def action_toggle_training(self) -> None:
        self._acted()
        self.rl_app.toggle_training()
        self.poll(force=True)

    def action_hand_step(self) -> None:
        self._acted()
        self.rl_app.hand("step")

    def action_hand_episode(self) -> None:
        self._acted()
        self.rl_app.hand("episode")

    def action_policy_update(self) -> None:
        self._acted()
        self.rl_app.policy_update()

    def action_reset(self) -> None:
        self._acted()
        self.rl_app.reset_agent()

    def action_speed(self, direction: int) -> None:
        self._acted()
        self.rl_app.change_speed(direction)
        self.poll(force=True)

    def action_toggle(self, name: str) -> None:
        self._acted()
        setattr(self, name, not getattr(self, name))
        for grid in self.query(GridView):
            setattr(grid, name, getattr(self, name))
        if not self.query(GridView):
            self.notify("values and arrows are drawn on grid worlds", timeout=2)

    def action_optimum(self) -> None:
        """Cycle the optimum overlay: off, marks, marks with V* as the tint, with V − V*."""
        self._acted()
        grids = list(self.query(GridView))
        if self.session.world.model is None:
            self.notify("this world has no transition model: no exact optimum to compare with", timeout=3)
            return
        if not grids:
            self.notify("the optimum overlay is drawn on grid worlds", timeout=2)
            return
        modes = OPTIMUM_MODES
        self.optimum_mode = modes[(modes.index(self.optimum_mode) + 1) % len(modes)]
        self.session.report_optimum = self.optimum_mode != "off"
        for grid in grids:
            grid.optimum_mode = self.optimum_mode
        if not self.rl_app.engine.training:
            self.rl_app.publish_soon()  # a snapshot with the comparison in it
        self.poll(force=True)

    def action_save(self) -> None:
        self._acted()
        self.rl_app.ask_save()

    def action_keep_best(self) -> None:
        self._acted()
        self.rl_app.toggle_keep_best()

    def action_load(self) -> None:
        self._acted()
        self.rl_app.ask_load()

    def action_change_scene(self) -> None:
        self._acted()
        self.rl_app.ask_scene()

    def action_edit_scene(self) -> None:
        self._acted()
        self.rl_app.edit_scene()

    def action_choose_algorithm(self) -> None:
        self._acted()
        select = self.query_one("#algo")
        select.focus()
        select.action_show_overlay()  # type: ignore[attr-defined]

    def action_human_mode(self) -> None:
        self._acted()
        toggle_play(self)

    def action_greedy_path(self) -> None:
        self._acted()
        self.path_note = "" if self.path_note else "…"
        for grid in self.query(GridView) if not self.path_note else ():
            grid.mark_path()
        self.poll(force=True)

    def action_race(self) -> None:
        self._acted()
        self.rl_app.ask_race()

    def action_internals(self) -> None:
        self._acted()
        self.internals_shown = not self.internals_shown
        self._place_internals()

    def _place_internals(self) -> None:
        place_internals(self, self.internals_shown, self.size.height < SHORT_ROWS)

    internals_shown = False  # i: the internals panel in the values panel's place
    capture = None  # the episode `R` records (rlplay/tui/captures.py)

    def action_save_screen(self) -> None:
        from rlplay.tui.captures import save_screen

        save_screen(self)

    def action_record_episode(self) -> None:
        from rlplay.tui.captures import EpisodeCapture

        self.capture = EpisodeCapture(self)

    def _capture(self, snap: "Snapshot") -> None:
        if self.capture is not None and self.capture.frame(snap):
            self.capture = None

    def action_help(self) -> None:
        self._acted()
        self.rl_app.show_help(self.help_keys())

    async def action_quit(self) -> None:
        self._acted()
        await self.rl_app.action_quit()
