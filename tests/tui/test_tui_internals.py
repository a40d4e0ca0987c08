"""The internals panel (i) and the bug settings in the app: what is drawn comes from the snapshot."""

from __future__ import annotations

from tui_support import make_app, sync, wait_for

from rlplay.core.world.scenes import load_scene
from rlplay.tui.widgets.agent_panel import ToggleField
from rlplay.tui.widgets.inspector import StepInspector
from rlplay.core.numbers import sci
from rlplay.core.agents.internals import Histogram
from rlplay.tui.widgets.internals_panel import InternalsPanel, bars, internals_text, sparkline

SIZE = (120, 36)


def test_sparkline_scales_to_its_own_range_and_keeps_the_last_values():
    assert sparkline([0.0, 1.0, 2.0, 3.0], 4) == "▁▃▆█"
    assert sparkline([5.0, 0.0, 7.0], 2) == "▁█" and sparkline([2.0, 2.0], 5) == "▁▁" and sparkline([], 3) == ""


def test_a_histogram_wider_than_its_room_adds_up_neighbouring_bins():
    hist = Histogram("h", (0, 4, 0, 4, 2, 2, 8, 0), 0.0, 1.0, 20)
    assert bars(hist) == bars(hist, 8) == bars(hist, 30) == "▁▅▁▅▃▃█▁"
    assert bars(hist, 4) == bars(hist, 5) == "▅▅▅█" and bars(hist, 2) == "▆█"


@sync
async def test_i_shows_the_internals_in_place_of_the_values_and_they_follow_training():
    app = make_app(load_scene("cartpole"), params={"learning_starts": 10, "train_freq": 8, "gradient_steps": 2})
    async with app.run_test(size=SIZE) as pilot:
        panel = app.screen.query_one(InternalsPanel)
        assert not panel.display and app.screen.query_one("#values").display
        await pilot.press("i")
        await pilot.pause()
        assert panel.display and not app.screen.query_one("#values").display
        for _ in range(3):
            await pilot.press("e")  # hand episodes: learning starts at step 10
        await wait_for(pilot, lambda: app.engine.session.snapshot.view.internals.updates > 0)
        # Drawn: what the panel shows is the latest snapshot's (equal, not the same object: each
        # snapshot crosses the worker's pipe as a copy, and a copy of the same moment is not redrawn).
        await wait_for(pilot, lambda: panel._inside == app.engine.session.snapshot.view.internals)
        inside = app.engine.session.snapshot.view.internals
        shown = str(panel.render())
        assert sci(inside.get("loss").last) in shown and "TD error" in shown
        assert f"Q(s,left)  " in shown and f"Q(s,right) " in shown and f"over {inside.q_values.states} stored" in shown
        assert shown == str(internals_text(inside, panel.size.width, app.get_css_variables()["warning"], ("left", "right")))
        await pilot.press("i")
        await pilot.pause()
        assert not panel.display and app.screen.query_one("#values").display


@sync
async def test_at_80x24_every_line_of_the_internals_fits_the_panel_whole():
    app = make_app(load_scene("cartpole"), params={"learning_starts": 10, "train_freq": 8, "gradient_steps": 2})
    async with app.run_test(size=(80, 24)) as pilot:
        panel = app.screen.query_one(InternalsPanel)
        await pilot.press("i")
        for _ in range(3):
            await pilot.press("e")
        await wait_for(pilot, lambda: app.engine.session.snapshot.view.internals.updates > 0)
        await wait_for(pilot, lambda: panel._inside is app.engine.session.snapshot.view.internals)
        await pilot.pause()
        lines = str(panel.render()).splitlines()
        # Facts, a sparkline per series, the TD histogram and Q per action: no line cut or wrapped, none below the panel.
        assert len(lines) == 3 + len(panel._inside.series) + 1 + 2 <= panel.size.height
        assert max(len(line) for line in lines) <= panel.size.width and not any("…" in line for line in lines), [l for l in lines if "…" in l]
        assert not app.screen.query_one(StepInspector).display  # its rows went to the internals
        await pilot.press("r")  # a fresh agent: a new session, its panels composed again, still as i left them
        await wait_for(pilot, lambda: app.screen.query_one(InternalsPanel) is not panel)
        await wait_for(pilot, lambda: app.screen.query_one(InternalsPanel).display)
        assert not app.screen.query_one(StepInspector).display and not app.screen.query_one("#values").display
        await pilot.press("i")
        await pilot.pause()
        assert app.screen.query_one(StepInspector).display and app.screen.query_one("#values").display


@sync
async def test_an_active_bug_is_marked_in_the_agent_panel_and_the_inspector_says_what_it_changed():
    app = make_app(load_scene("cartpole-tutorial"), params={"bug_no_target_network": True})
    async with app.run_test(size=SIZE) as pilot:
        fields = {f.param: f for f in app.screen.query(ToggleField)}
        assert fields["bug_no_target_network"].has_class("-bug-on")
        assert not fields["bug_replay_of_one"].has_class("-bug-on")
        for _ in range(40):  # learning starts after 32 steps
            await pilot.press("n")
        await wait_for(pilot, lambda: app.engine.session.snapshot.last_step is not None
                       and app.engine.session.snapshot.last_step.update.kind == "batch")
        await pilot.pause()
        note = app.engine.session.snapshot.last_step.update.bug_note
        assert "from the Q-network itself — without the bug" in note
        assert note.split(" — ")[0] in str(app.screen.query_one(StepInspector).render())
        await pilot.press("i")
        await pilot.pause()
        assert "⚠ bug on: no target network" in str(app.screen.query_one(InternalsPanel).render())
