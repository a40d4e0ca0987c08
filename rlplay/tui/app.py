"""The rlplay app: watch, steer and step an agent while it learns.

One engine does everything that touches the session: training, hand steps, building a new
session (which may import torch), saving and loading — in a worker process
(:mod:`rlplay.core.run.remote`; inside it, the thread engine of :mod:`rlplay.core.run.jobs`) while
this one only draws. The UI enqueues jobs and named commands and polls the published snapshot; the
engine reports back only rare events (a job finished, an error, a new session) with ``post_message``.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING, Iterable

from textual.app import App, SystemCommand
from textual.message import Message
from textual.screen import Screen
from textual.worker import get_current_worker

from rlplay.core.errors import RlplayError
from rlplay.core.paths import typed_scene
from rlplay.core.run.jobs import RELOAD, Job
from rlplay.core.run.remote import ProcessEngine
from rlplay.core.world.scenes import Scene, SceneText, bundled_names, load_scene
from rlplay.tui.agent_watch import AgentWatcher, fits_quietly
from rlplay.tui.collector import Collector
from rlplay.tui.keys import CommandScreen
from rlplay.tui.pace import SPEEDS
from rlplay.tui.app_dialogs import AppDialogs

# The agents, the session and the main screen (numpy with them) are imported where used: with
# ``first`` (``rlplay play``) the first frame is drawn before them (rlplay.tui.first_frame).
if TYPE_CHECKING:
    from rlplay.core.race.contestants import Contestant
    from rlplay.core.race.runner import Race
    from rlplay.core.run.session import Session
    from rlplay.core.world.editing import SceneDraft
    from rlplay.tui.first_frame import FirstFrame
    from rlplay.tui.screens.main import MainScreen


# Beside the worker (which sends up to 30 snapshots a second): 20 a second kept the cliff's p95
# between redraws at 53 ms; at 30 the UI's frames took the worker's CPU (0.71 of headless on a
# 120x120 maze against 1.04 at 20, on this 2-core machine).
WORKER_POLL_HZ = 20.0


class EngineError(Message):
    def __init__(self, job: Job, error: BaseException) -> None:
        super().__init__()
        self.job, self.error = job, error


class SessionChanged(Message):
    def __init__(self, session: "Session", job: Job) -> None:
        super().__init__()
        self.session, self.job = session, job


class JobDone(Message):
    def __init__(self, job: Job) -> None:
        super().__init__()
        self.job = job


def editor_app(draft: "SceneDraft", **kwargs) -> "RlplayApp":
    """``rlplay edit``: the editor first, over a playground on the edited world (the default one
    until it is valid), whose session the worker builds behind the editor's first frame."""
    from rlplay.core.run.preview import preview_scene
    from rlplay.tui.first_frame import FirstFrame

    scene = draft.scene if draft.scene is not None else load_scene("gridworld", light=True)
    seen = preview_scene(scene, None, (), None)
    if seen is None:  # an agent only its own code describes: the session built here first
        from rlplay.core.run.session import Session

        return RlplayApp(Session(scene), edit=draft, **kwargs)
    first = FirstFrame(seen, ("edit", SceneText(draft.text(), draft.name, draft.source)))
    return RlplayApp(None, first=first, edit=draft, **kwargs)


class RlplayApp(AppDialogs, App):
    """``RlplayApp(session).run()``, or ``RlplayApp(None, first=...)``: the first frame drawn from the
    scene file, the session built in a worker process. ``deterministic=True`` (tests): no cursor blink."""

    CSS_PATH = "rlplay.tcss"
    TITLE = "rlplay"

    def __init__(self, session: "Session | None", *, speed: float | None = None, poll_hz: float | None = None,
                 deterministic: bool = False, train: bool = False, edit: "SceneDraft | None" = None,
                 race: list[Contestant] | None = None, race_workers: int | None = None,
                 race_metrics: str | None = None, first: "FirstFrame | None" = None) -> None:
        super().__init__()
        self.draft = edit  # the world being edited; ``edit`` opens the editor on it first (``rlplay edit``)
        self.first = first  # until the worker's first session is here: what the first frame is drawn from
        self.engine = ProcessEngine(session, on_error=lambda job, exc: self.post_message(EngineError(job, exc)),
                             on_session=lambda s, job: self.post_message(SessionChanged(s, job)),
                             on_done=lambda job: self.post_message(JobDone(job)),
                             **({"recipe": first.recipe} if first is not None else {}))
        self.speed = speed
        self.poll_hz = poll_hz or WORKER_POLL_HZ  # how often the screen looks for a new snapshot
        self.deterministic = deterministic
        self._train_on_start = train
        self._resume_on_error = False
        self.shown_session: "Session | None" = session  # the session the screen is composed for
        self._fits: dict[str, list[str]] = {}
        self.last_path: str | None = None
        self.keep_best: bool | None = None  # set by the b key and kept for every new session; None: the scene's
        self._race_on_start = race
        self.race_workers, self.race_metrics = race_workers, race_metrics
        self.race: Race | None = None  # the race on screen, if one is
        self.collector = Collector()  # the collector out of the frames' way (rlplay.tui.collector)

    @property
    def session(self) -> "Session":
        return self.engine.session

    def get_default_screen(self) -> Screen:
        if self.first is not None:
            from rlplay.tui.first_frame import FirstFrameScreen

            return FirstFrameScreen(self.first)
        from rlplay.tui.screens.main import MainScreen

        return MainScreen()

    def on_mount(self) -> None:
        self.run_worker(self._engine_loop, thread=True, name="engine", group="engine", exit_on_error=False)
        self.call_after_refresh(self._started)
        self.agent_watch = AgentWatcher(self)
        if self.first is None:
            self.agent_watch.follow(self.session.algo)
        self._titles()
        self.find_optimum()
        if self.draft is not None:
            from rlplay.tui.screens.editor import EditorScreen

            self.push_screen(EditorScreen(self.draft, standalone=True))
        if self._race_on_start:
            self.start_race(self._race_on_start)
        elif self._train_on_start:
            self.toggle_training()

    def _started(self) -> None:
        """The first frame is on screen: the worker starts (its start costs CPU), and the collector,
        off for the start-up (rlplay.cli.main), comes back, the start-up's objects frozen out of it."""
        self.engine.start()
        self.engine.drawn()
        self.collector.settle()

    def _engine_loop(self) -> None:
        worker = get_current_worker()
        self.engine.loop(lambda: worker.is_cancelled)

    def _titles(self) -> None:
        session = self.session if self.first is None else self.first.preview
        self.title = f"rlplay · {session.scene.title}"
        self.sub_title = f"{session.algo} · seed {session.seed}"

    @property
    def main(self) -> "MainScreen | None":
        from rlplay.tui.screens.main import MainScreen

        for screen in self.screen_stack:
            if isinstance(screen, MainScreen):
                return screen
        return None

    def _poll(self, force: bool = True) -> None:
        main = self.main
        if main is not None and main.is_mounted:
            main.poll(force=force)

    # --- what the keys do ------------------------------------------------------------------
    def toggle_training(self) -> None:
        if self.engine.training:
            self.engine.pause()
        else:
            self.engine.submit(Job("train", rate=self.speed))

    def pause(self) -> bool:
        """Pause; returns whether training was running."""
        was = self.engine.training
        self.engine.pause()
        return was

    def hand(self, kind: str) -> None:
        self.engine.pause(hand=False)  # training stops; earlier hand episodes still run
        self.engine.submit(Job(kind))

    def policy_update(self) -> None:
        """Policy iteration's greedy improvement now (u), between two training runs; the note is shown."""
        self._between_runs("policy_update")

    def change_speed(self, direction: int) -> None:
        i = SPEEDS.index(self.speed) if self.speed in SPEEDS else len(SPEEDS) - 1
        self.speed = SPEEDS[min(max(i + direction, 0), len(SPEEDS) - 1)]
        if self.pause():  # restart the run at the new rate
            self.engine.submit(Job("train", rate=self.speed))

    def publish_soon(self) -> None:
        """Paused: apply a hyperparameter change now so the panels show it."""
        self.engine.submit(Job("call", command="publish"))

    def find_optimum(self) -> None:
        """Find the world's exact optimum for the agent's γ beside training (the engine's search
        thread), for the plot's reference line and the `o` overlay. Cached per world and γ."""
        self.engine.find_optimum()

    def _replace(self, how: str, what: object, label: str, resume_on_error: bool) -> None:
        """A new session, built where the session lives (rlplay.core.run.commands, "build")."""
        was = self.pause()
        self._resume_on_error = was and resume_on_error  # before submitting: the job may fail at once
        self.engine.submit(Job("call", command="build", args=(how, what, self.keep_best), label=label))

    def reset_agent(self) -> None:
        self._replace("reset", None, "Agent reset", False)

    def switch_algorithm(self, algo: str) -> None:
        self._replace("algo", algo, f"Algorithm: {algo}", True)

    def switch_scene(self, ref: str) -> None:
        scene_ref = self.typed(ref, lambda text: typed_scene(text, bundled_names()))
        if scene_ref is not None:
            self._replace("scene", scene_ref, f"Scene: {ref}", True)

    def _between_runs(self, command: str, *args: object) -> None:
        """Run ``command`` on the session between two training runs: pause, run it, carry on if it ran."""
        was = self.pause()
        self.engine.submit(Job("call", command=command, args=args))
        if was:
            self.engine.submit(Job("train", rate=self.speed))

    def save(self, path: str) -> None:
        """Save what the status bar says ``s`` saves: the kept best evaluation's agent, or the current one."""
        target = self.typed(path)
        if target is not None:
            self.last_path = path
            self._between_runs("save", target)

    def toggle_keep_best(self) -> None:
        current = self.keep_best if self.keep_best is not None else self.session.snapshot.keeps_best
        on = self.keep_best = not current
        self._between_runs("keep_best", on)

    def load(self, path: str) -> None:
        source = self.typed(path)
        if source is not None:
            self.last_path = path
            self._replace("load", source, f"Loaded {path}", True)

    def start_race(self, contestants: list[Contestant]) -> None:
        """Pause this session and race ``contestants`` on a screen of their own; x comes back here."""
        from rlplay.core.race.runner import (
            Race,  # races are rare: not on the first frame's bill
        )
        from rlplay.tui.screens.race import RaceScreen

        self.pause()
        try:
            self.race = Race(contestants, workers=self.race_workers, metrics_dir=self.race_metrics)
        except RlplayError as exc:
            self.notify(str(exc), title="Could not race", severity="error", timeout=8)
            return
        self.push_screen(RaceScreen(self.race))

    def race_against(self, algo: str, settings: str, seeds: str) -> None:
        from rlplay.core.race.contestants import against

        try:
            contestants = against(self.session, algo, settings, seeds)
        except RlplayError as exc:
            self.notify(str(exc), title="Could not race", severity="error", timeout=8)
            return
        self.start_race(contestants)

    def ask_race(self) -> None:
        from rlplay.tui.screens.dialogs import RaceDialog

        self.pause()
        session = self.session
        self.push_screen(RaceDialog(session.algo, self.algorithms_for(session.scene)),
                         lambda answer: answer and self.race_against(*answer))

    def algorithms_for(self, scene: Scene) -> list[str]:
        """Every algorithm that fits the scene (cached: the check may build a gym env)."""
        from rlplay.core import agents

        if scene.source not in self._fits:
            self._fits[scene.source] = [a for a in agents.names() if fits_quietly(a, scene)]
        mine = self.session.algo  # a file or module agent is listed while it is the one in use
        return self._fits[scene.source] + ([mine] if mine not in self._fits[scene.source] else [])

    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        yield from super().get_system_commands(screen)
        owner: Screen | None = screen
        if not isinstance(owner, CommandScreen):  # a dialog: the commands of the screen under it
            owner = next((s for s in reversed(self.screen_stack) if isinstance(s, CommandScreen)), None)
        if isinstance(owner, CommandScreen):
            yield from owner.commands()

    # --- what the engine reports -----------------------------------------------------------
    def on_engine_error(self, message: EngineError) -> None:
        from rlplay.core.run.user_code import AgentRaised
        from rlplay.tui.widgets.error_panel import show_agent_error

        error = message.error
        if self.first is not None:  # no session yet: the worker could not build it (bad input)
            self.first.failed(self, error)
            return
        if isinstance(error, AgentRaised):  # the agent's own code: its traceback in a panel, paused
            self.engine.pause()
            show_agent_error(self, error)
            self.notify(str(error), title="Your agent raised", severity="error", timeout=6)
            return
        text = str(error) if isinstance(error, RlplayError) else f"{type(error).__name__}: {error}"
        title = "Could not do that" if message.job.kind == "call" else "Training stopped"
        self.notify(text, title=title, severity="error", timeout=8)
        self.engine.pause()
        if message.job.kind == "call" and self._resume_on_error:
            self._resume_on_error = False
            self.engine.submit(Job("train", rate=self.speed))
        main = self.main
        if main is not None and main.is_mounted and message.job.kind == "call":
            # A refused algorithm switch: show the algorithm still in use.
            for select in main.query("#algo"):
                select.value = self.session.algo  # type: ignore[attr-defined]
        self._poll()

    async def on_session_changed(self, message: SessionChanged) -> None:
        from rlplay.tui.widgets.error_panel import clear_agent_error

        self._resume_on_error = False
        first, self.first = self.first, None
        main = self.main
        if first is not None:  # the worker's first session: the main screen in the first frame's place
            await first.arrived(self)
        else:
            self._titles()
            self.find_optimum()
        if main is not None:
            await main.recompose()
            main.poll(force=True)
        self.call_after_refresh(self.collector.settle, True)  # the new screen's objects live as long as it does
        self.shown_session = message.session
        self.agent_watch.follow(message.session.algo)
        clear_agent_error(self)
        if message.job.label:
            self.notify(message.job.label, timeout=3)

    async def on_job_done(self, message: JobDone) -> None:
        from rlplay.tui.widgets.error_panel import clear_agent_error

        job = message.job
        if job.kind == "call" and not job.failed and isinstance(job.result, str):
            self.notify(job.result, timeout=4)
        if not job.failed and self.session.failed is None:
            clear_agent_error(self)  # the step it raised in is done now
        main = self.main
        if job.label == RELOAD and not job.failed and main is not None:
            await main.recompose()  # the panel's fields from the new Config
        self._poll()

    # --- tests and benchmarks --------------------------------------------------------------
    async def settle(self) -> None:
        """Wait until every queued job is done and drawn (never while training runs on)."""
        await asyncio.to_thread(self.engine.wait_idle)
        await asyncio.sleep(0)
        self._poll()

    # --- quitting --------------------------------------------------------------------------
    async def action_quit(self) -> None:
        if self.race is not None:
            self.race.close()
        self.engine.close(timeout=1.0)
        self.exit()

    def on_unmount(self) -> None:
        if self.race is not None:
            self.race.close()
        self.collector.release()
        self.engine.close(timeout=1.0)
        self.engine.wait_closed()  # the worker ended while the app shut down: no process outlives it

