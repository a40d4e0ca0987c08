"""The main screen: world, returns, agent settings, values and the last step, around one session.

It polls ``engine.session.snapshot`` on a timer and hands each panel the snapshot; panels compare
their own inputs and repaint only when those changed. A new session (reset, scene, algorithm,
load) recomposes the screen.
"""

from __future__ import annotations

import time
from collections import deque
from functools import partial
from typing import TYPE_CHECKING, Any, Iterable, cast

import numpy as np
from textual import on
from textual.app import ComposeResult, SystemCommand
from textual.binding import Binding
from textual.containers import Horizontal, ScrollableContainer, Vertical
from textual.css.query import NoMatches
from textual.widgets import Header

from rlplay.core import agents
from rlplay.core.envs.gridworld import GridWorld
from rlplay.core.envs.labels import action_names, state_labeller
from rlplay.core.params import specs
from rlplay.core.run.watch import Watched
from rlplay.core.world.scenes import bundled_names
from rlplay.tui.controls import AppControls
from rlplay.tui.found import Found
from rlplay.tui.human_play import HumanPlay, draw_path, toggle_play
from rlplay.tui.keys import CommandScreen
from rlplay.tui.screens.main_actions import SHORT_ROWS, MainActions
from rlplay.tui.screens.main_keys import MAIN_KEYS
from rlplay.tui.widgets.agent_panel import AgentPanel
from rlplay.tui.widgets.challenge_panel import ChallengePanel
from rlplay.tui.widgets.error_line import ErrorLine
from rlplay.tui.widgets.grid_view import GridView
from rlplay.tui.widgets.world_views import gym_view
from rlplay.tui.widgets.inspector import StepInspector
from rlplay.tui.widgets.internals_panel import InternalsPanel
from rlplay.tui.widgets.key_bar import KeyBar
from rlplay.tui.widgets.qtable import CurrentValues, QTable
from rlplay.tui.widgets.returns_slot import ReturnsSlot
from rlplay.tui.widgets.status_bar import StatusBar

if TYPE_CHECKING:
    from rlplay.core.run.snapshot import Snapshot

PLOT_PERIOD = 0.5  # seconds between plot redraws while training: plotext is the dearest panel


class MainScreen(MainActions, CommandScreen):
    BINDINGS = MAIN_KEYS

    def __init__(self) -> None:
        super().__init__()
        self.show_values = True
        self.show_policy = True
        self.show_trail = True
        self.optimum_mode = "off"
        self._version = -1
        self._watching: tuple | None = None  # what the session was last told the panels show
        self._optimum_asked: float | None = None  # the γ an optimum was last asked for
        self._was_running = False
        self._last_plot = 0.0
        self._error_line = ErrorLine()  # prediction agents plot their RMS error, not their returns
        self.redraws: deque[float] = deque(maxlen=10_000)  # redraw times, for the benchmark
        self.last_action_at = 0.0  # when a key's action last ran, for the benchmark
        self._listed = False  # whether the algorithm chooser has been given every algorithm
        self.play: HumanPlay | None = None  # "you play" (m): the keys take actions
        self.path_note = ""  # g: the greedy path's status ("" when not drawn)
        self.found = Found(self)  # the panels by selector: a frame asks for them a dozen times

    @property
    def rl_app(self) -> AppControls:
        return cast(AppControls, self.app)

    # --- layout ----------------------------------------------------------------------------
    def compose(self) -> ComposeResult:
        session = self.rl_app.engine.session
        self.session = session
        self.found.forget()
        self._version = -1
        self._watching = None
        self._optimum_asked = session.gamma
        scene, env = session.scene, session.env
        labeller = state_labeller(session)
        self.set_class(self.app.size.width >= 110, "-wide")  # now: a class set after mounting restyles every widget
        self.set_class(self.app.size.height < SHORT_ROWS, "-short")
        yield Header()
        yield StatusBar(id="status")
        with Horizontal(id="body"):
            with Vertical(id="left"):
                with ScrollableContainer(id="world") as world:
                    world.border_title = scene.title
                    if isinstance(env, GridWorld):
                        grid = GridView(env, id="grid")
                        grid.show_values, grid.show_policy, grid.show_trail = self.show_values, self.show_policy, self.show_trail
                        grid.optimum_mode = self.optimum_mode
                        session.report_optimum = self.optimum_mode != "off"
                        yield grid
                    else:
                        yield gym_view(scene, env)
                self._error_line = ErrorLine(getattr(scene.env, "id", ""))
                yield ReturnsSlot(dict(solved=scene.solved), id="plot")
            with Vertical(id="right"):
                cls = agents.agent_class(session.algo)
                # At start the other algorithms join the chooser after the first frame (listing them
                # imports them all); a new session lists them at once.
                algorithms = self.rl_app.algorithms_for(scene) if self._listed else [session.algo]
                panel = AgentPanel(session.algo, algorithms, specs(cls.Config),
                                   lambda: self.session.snapshot.hyperparameters, self._set_hyperparameter,
                                   cls.update_rule, id="agent")
                panel.border_title = "Agent"
                yield panel
                if scene.challenge is not None and isinstance(env, GridWorld):
                    yield ChallengePanel(scene, lambda cells: [g.mark_path(cells) for g in self.query(GridView)], id="challenge")
                names = action_names(session)
                if session.snapshot.view.q_table is not None:
                    values = QTable(names, labeller, id="values")
                    values.border_title = "Q-table"
                else:
                    values = CurrentValues(names, id="values")
                    values.border_title = "Values"
                yield values
                yield InternalsPanel(names, id="internals")  # in the values panel's place while shown (i)
                inspector = StepInspector(names, labeller, id="inspector")
                inspector.mover = (session.algo, cls.on_policy)
                inspector.border_title = "Last step"
                yield inspector
        yield KeyBar(self.BINDINGS)
        self.refresh_bindings()  # a new algorithm may bring or take away the policy-update key
        if self.internals_shown:  # a new session's panels, still shown as they were
            self.call_after_refresh(self._place_internals)

    def on_mount(self) -> None:
        self.set_interval(1 / self.rl_app.poll_hz, self.poll)
        self.poll()
        self.call_after_refresh(self._list_algorithms)
        if getattr(self.app, "start_playing", False):  # rlplay play --human
            self.app.start_playing = False  # type: ignore[attr-defined]
            toggle_play(self)

    def _list_algorithms(self) -> None:
        self._listed = True
        for panel in self.query(AgentPanel):
            panel.set_algorithms(self.rl_app.algorithms_for(self.session.scene))

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        # The policy-update key exists only where there is a policy to update: in the footer too.
        if action == "policy_update":
            return self.rl_app.engine.session.has_policy_update
        return self.play is None or action in ("human_mode", "greedy_path")  # playing: the keys are the world's

    def on_key(self, event: Any) -> None:
        if self.play is not None and self.play.key(event.key, event.character):
            event.stop()
            event.prevent_default()

    def on_resize(self) -> None:
        self.set_class(self.size.width >= 110, "-wide")
        self.set_class(self.size.height < SHORT_ROWS, "-short")
        if self.internals_shown:
            self._place_internals()

    def on_screen_resume(self) -> None:
        self.poll()

    # --- drawing ---------------------------------------------------------------------------
    def poll(self, force: bool = False) -> None:
        """Show the latest snapshot; each panel repaints only if its own inputs changed."""
        app = self.rl_app
        session = app.engine.session
        if session is not self.session:
            return  # a new session: the SessionChanged message recomposes the screen
        snap: Snapshot = session.snapshot
        running = app.engine.training
        try:
            self.found.one(StatusBar).finding_optimum = app.engine.optimum_search.busy
            if (snap.version, snap.learning) == self._version and running == self._was_running and not force:
                return
            self._draw(snap, running)
        except NoMatches:
            return  # being recomposed or torn down (quitting): nothing to draw on

    def _draw(self, snap: "Snapshot", running: bool) -> None:
        status = self.found.one(StatusBar)
        self._version, self._was_running = (snap.version, snap.learning), running  # learning: a round's progress
        self.redraws.append(time.perf_counter())
        status.running, status.speed = running, self.rl_app.speed
        status.show(snap)
        self._follow_optimum(snap)
        for grid in self.found.all(GridView):
            grid.set_optimum(snap.optimum, snap.optimum_report)
        for widget in self.found.all("#grid, #cartpole, #approx, #ansi, #observation, #tuple-state, #book"):
            widget.show(snap)  # type: ignore[attr-defined]
        if self.capture is not None:  # `m`: this draw is a frame of the recorded episode
            self.call_after_refresh(self._capture, snap)
        # The ε field shows the ε in use: a schedule (DQN's linear fall) moves it away from the setting.
        shown = dict(snap.hyperparameters)
        if snap.epsilon is not None and "epsilon" in shown:
            shown["epsilon"] = snap.epsilon
        self.found.one(AgentPanel).show(shown)
        values = self.found.one("#values")
        if isinstance(values, QTable):
            values.show(snap.view.q_table, int(snap.obs) if np.ndim(snap.obs) == 0 else None)
        else:
            values.show(snap.view)  # type: ignore[attr-defined]
        self._watch(values)
        self.found.one(StepInspector).show(snap.last_step)
        self.found.one(InternalsPanel).show(snap.view.internals)
        draw_path(self, snap, running)
        now = time.monotonic()
        slot = self.found.one(ReturnsSlot)
        errors = self._error_line.points(snap)
        slot.optimum = snap.optimum.best_return if snap.optimum is not None and errors is None else None
        slot.title = self._error_line.title if errors is not None else None
        if not running or now - self._last_plot >= PLOT_PERIOD:
            if slot.show(errors or snap.history, snap.markers, snap.evaluations, human=snap.human_returns):
                self._last_plot = now

    def _follow_optimum(self, snap: "Snapshot") -> None:
        """A new γ (typed in while training, say): ask for the optimum that goes with it, once."""
        gamma = snap.hyperparameters.get("gamma")
        if snap.optimum is not None and gamma is not None and snap.optimum.gamma != gamma != self._optimum_asked:
            self._optimum_asked = gamma
            self.rl_app.find_optimum()

    def _watch(self, values: Any) -> None:
        """Tell the session which states the panels show, so that while training it copies only those."""
        grids = self.found.all(GridView)
        rows = values.size.height if isinstance(values, QTable) else 0
        watching = (grids[0].shown() if grids else None, rows)
        if watching == self._watching:
            return
        self._watching = watching
        around = grids[0].watched() if grids else None
        n_states = self.session.world.n_states
        if n_states is None or (grids and around is None):
            self.session.watch = None  # everything is on screen (or not a table at all)
            return
        always = tuple(int(i) for w in self.query("#book") if hasattr(w, "states") for i in w.states)  # Blackjack's map
        self.session.watch = Watched(rows, n_states, around, always)

    # --- the palette and the help --------------------------------------------------------
    def more_commands(self) -> Iterable[SystemCommand]:
        app = self.rl_app
        for name in bundled_names():
            yield SystemCommand(f"Scene: {name}", f"Open the bundled scene {name}", partial(app.switch_scene, name))
        for algo in app.algorithms_for(app.engine.session.scene):
            yield SystemCommand(f"Algorithm: {algo}", f"Switch to {algo}", partial(app.switch_algorithm, algo))
        yield SystemCommand("Agent from a file", "Your own agent class: FILE.py:Class or module:Class", app.ask_agent_file)

    def help_line(self, binding: Binding) -> tuple[str, str]:
        key, what = super().help_line(binding)
        return key, what + (" (policy iteration)" if binding.action == "policy_update" else "")

    # --- messages from the panels ----------------------------------------------------------
    def _set_hyperparameter(self, name: str, value: Any) -> Any:
        """The agent panel's setter: the session checks the value now and applies it between two steps."""
        applied = self.session.set_hyperparameter(name, value)
        if not self.rl_app.engine.training:
            self.rl_app.publish_soon()  # paused: a snapshot with the new value in it
        return applied

    @on(AgentPanel.AlgorithmChosen)
    def _algorithm(self, event: AgentPanel.AlgorithmChosen) -> None:
        self.rl_app.switch_algorithm(event.algo)
