"""`rlplay play`'s and `rlplay edit`'s first frame: drawn from the scene file while the worker builds the session; what
is pressed or typed meanwhile acts on the session once it is there."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from tui_support import sync, wait_for, wait_for_session

from rlplay.core.run.preview import preview
from rlplay.core.run.session import Session
from rlplay.core.world.editing import SceneDraft
from rlplay.core.world.scenes import load_scene
from rlplay.tui.app import RlplayApp, editor_app
from rlplay.tui.first_frame import FirstFrame, FirstFrameScreen, SceneGrid
from rlplay.tui.screens.editor import EditorScreen
from rlplay.tui.screens.main import MainScreen
from rlplay.tui.widgets.agent_panel import HyperInput
from rlplay.tui.widgets.key_bar import KeyBar

SIZE = (120, 36)


def first_frame_app(scene: str, *settings: tuple[str, str, str], speed: float | None = None) -> RlplayApp:
    """The app `rlplay play SCENE` runs, with a worker that starts only when the test says (``go``)."""
    seen = preview(scene, None, settings, None)
    app = RlplayApp(None, first=FirstFrame(seen, seen.recipe(None, settings, None)), speed=speed,
                    deterministic=True)
    app.go = app.engine.start
    app.engine.start = lambda: None
    return app


def screen_text(app: RlplayApp) -> str:
    grid = app.screen.query_one(SceneGrid)
    lines = [grid.render_line(y).text for y in range(grid.size.height)]
    fields = [f"{f.param}={f.value}" for f in app.screen.query(HyperInput)]
    return "\n".join([*lines, *fields, app.screen.query_one(KeyBar).render().plain])


@sync
async def test_the_first_frame_shows_the_world_settings_and_keys_before_the_session_exists():
    app = first_frame_app("cliff", ("epsilon", "--epsilon", "0.2"))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert isinstance(app.screen, FirstFrameScreen) and app.session is None and app.engine.process is None
        text = screen_text(app)
        rows = load_scene("cliff").env.rows
        assert text.count("C") >= rows[-1].count("C") and "G" in text and "●" in text  # the cliff, the goal, the agent
        assert "● agent" in text and "cliff" in text
        assert "alpha=0.5" in text and "epsilon=0.2" in text and "gamma=1" in text
        assert "train/pause" in text and "quit" in text
        assert app.title == "rlplay · Cliff walking" and app.sub_title == f"{load_scene('cliff').algo} · seed 0"
        app.go()
        await wait_for(pilot, lambda: isinstance(app.screen, MainScreen) and app.session is not None)
        await pilot.pause()  # the main screen's Header sets its title after mounting: not torn down before
        await app.settle()
        assert app.session.snapshot.hyperparameters["epsilon"] == 0.2


@sync
async def test_keys_and_settings_given_before_the_session_act_on_it_in_order():
    scene = load_scene("cliff")
    reference = Session(scene)
    reference.set_hyperparameter("alpha", 0.25)
    for _ in range(2):
        reference.step()
    reference.run(episodes=1, publish_hz=0)
    app = first_frame_app("cliff")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        app.screen.query_one("#hp-alpha", HyperInput).focus()
        await pilot.press("end", *["backspace"] * 8, *"0.25", "enter")  # typed, then checked by its spec
        await pilot.press("escape", "n", "n", "e")
        assert app.first.queued == [("set", "alpha", "0.25"), ("action", "hand_step"), ("action", "hand_step"),
                                    ("action", "hand_episode")]
        app.go()
        await wait_for(pilot, lambda: isinstance(app.screen, MainScreen) and app.session is not None)
        await pilot.pause()  # the main screen's Header sets its title after mounting: not torn down before
        await app.settle()
        await wait_for(pilot, lambda: app.session.snapshot.steps == reference.total_steps)
        snap = app.session.snapshot
        assert snap.hyperparameters["alpha"] == 0.25 and snap.episodes == 1
        np.testing.assert_array_equal(snap.view.q_table, reference.agent.view(reference.obs).q_table)
    reference.close()


@sync
async def test_space_and_speed_pressed_before_the_session_train_at_that_speed():
    app = first_frame_app("cliff", speed=50)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        speed = app.speed
        await pilot.press("plus", "space")
        app.go()
        await wait_for(pilot, lambda: isinstance(app.screen, MainScreen) and app.session is not None)
        await pilot.pause()  # the main screen's Header sets its title after mounting: not torn down before
        await wait_for(pilot, lambda: app.engine.training and app.session.snapshot.steps > 0)
        assert app.speed is not None and app.speed > speed
        await pilot.press("space")
        assert not app.engine.training


FIRST_FRAME_IMPORTS = """
import asyncio, sys
from rlplay.core.run.preview import preview
from rlplay.core.world.editing import SceneDraft
from rlplay.tui.app import RlplayApp, editor_app
from rlplay.tui.first_frame import FirstFrame, FirstFrameScreen
from rlplay.tui.screens.editor import EditorScreen
shown, at_first_frame = (EditorScreen, "edit") if sys.argv[1] == "edit" else (FirstFrameScreen, "play"), []
mount = shown[0].on_mount
def on_mount(self):  # noted once the first frame is drawn, before what follows it (the main screen's imports)
    self.call_after_refresh(lambda: at_first_frame.append(sorted(m for m in ("numpy", "gymnasium", "torch", "multiprocessing") if m in sys.modules)))
    mount(self)
shown[0].on_mount = on_mount
async def main():
    if shown[1] == "edit":
        app = editor_app(SceneDraft.open("cliff", light=True))
    else:
        seen = preview("gridworld", None, (), None)
        app = RlplayApp(None, first=FirstFrame(seen, seen.recipe(None, (), None)))
    app.engine.start = lambda: None
    async with app.run_test(size=(120, 36)) as pilot:
        await pilot.pause()
        print(type(app.screen).__name__, at_first_frame[0])
asyncio.run(main())
"""


@pytest.mark.parametrize("command, screen", [("play", "FirstFrameScreen"), ("edit", "EditorScreen")])
def test_the_first_frame_comes_before_numpy_gymnasium_torch_and_multiprocessing(command, screen):
    done = subprocess.run([sys.executable, "-c", FIRST_FRAME_IMPORTS, command], capture_output=True, text=True, timeout=120)
    assert done.stdout.strip().splitlines()[-1:] == [f"{screen} []"], done.stderr


@sync
async def test_rlplay_edit_is_drawn_from_the_file_then_checked_and_plays_once_the_session_is_here():
    app = editor_app(SceneDraft.open("cliff", light=True), deterministic=True)
    go, app.engine.start = app.engine.start, lambda: None
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert isinstance(app.screen, EditorScreen) and app.session is None
        await wait_for(pilot, lambda: app.screen.draft.checked)  # checked once drawn, the agents imported
        assert "valid: p plays it" in str(app.screen.query_one("#ed-problem").render())
        go()
        await wait_for(pilot, lambda: app.first is None and app.session is not None)
        assert isinstance(app.screen, EditorScreen)  # the session is there under the editor, which stays
        await pilot.press("down", "h", "p")  # a hole, then play it
        await wait_for_session(pilot, lambda s: s.scene.text == app.draft.text())
        assert isinstance(app.screen, MainScreen) and app.session.scene.env.rows[1][0] == "H"
        await pilot.press("n")
        await app.settle()
        assert app.session.snapshot.steps == 1


@sync
async def test_a_saved_agents_first_frame_shows_its_counters_then_the_loaded_session(tmp_path):
    from rlplay.core.run.preview import preview_saved
    from rlplay.tui.widgets.status_bar import StatusBar

    trained = Session(load_scene("cliff"))
    trained.run(episodes=4, publish_hz=0)
    path = str(tmp_path / "cliff.rlplay")
    trained.save(path)
    steps = trained.total_steps
    trained.close()
    app = RlplayApp(None, first=FirstFrame(preview_saved(path, None), ("load", path, None)), deterministic=True)
    go, app.engine.start = app.engine.start, lambda: None
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        shown = app.screen.query_one(StatusBar).render().plain
        assert isinstance(app.screen, FirstFrameScreen) and "Episode 4" in shown and f"Steps {steps:,}" in shown
        await pilot.press("n")
        go()
        await wait_for(pilot, lambda: isinstance(app.screen, MainScreen) and app.session is not None)
        await pilot.pause()  # the main screen's Header sets its title after mounting: not torn down before
        await app.settle()
        await wait_for(pilot, lambda: app.session.snapshot.steps == steps + 1)
        assert app.session.snapshot.episodes == 4


@sync
async def test_q_before_the_session_arrives_leaves_no_worker_behind():
    app = first_frame_app("cartpole")  # torch: the worker takes a while to build it
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        app.go()
        process = app.engine.process
        assert process is not None and isinstance(app.screen, FirstFrameScreen)
        await pilot.press("q")
    process.join(2.0)
    assert not process.is_alive()
