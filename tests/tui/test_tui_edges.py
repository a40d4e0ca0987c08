"""What a newcomer meets at 80 × 24 and in the agent panel: the footer, fields, dialogs, the plot."""

from __future__ import annotations

import io
import re

import pytest
from rich.console import Console
from tui_support import idle_snapshot, inspect, make_app, sync

from rlplay.core import agents
from rlplay.core.world.scenes import bundled_names, load_scene
from rlplay.tui.widgets.plot_range import padded_range

SMALL = (80, 24)


def screen_text(app) -> str:
    """The screen as plain text, as a terminal of the app's size would show it."""
    width, height = app.size
    console = Console(width=width, height=height, file=io.StringIO(), force_terminal=True, color_system=None,
                      record=True, legacy_windows=False, safe_box=False)
    console.print(app.screen._compositor.render_update(full=True, screen_stack=app._background_screens))
    return console.export_text()


@sync
async def test_help_and_quit_are_in_the_footer_at_80_columns():
    app = make_app("gridworld")
    async with app.run_test(size=SMALL) as pilot:
        await pilot.pause()
        footer = screen_text(app).splitlines()[-1]
        assert "? help" in footer and "q quit" in footer and "space train/pause" in footer
        assert footer.rstrip().endswith("^p palette")
        from rlplay.tui.screens.dialogs import HelpScreen
        from rlplay.tui.widgets.key_bar import KeyBar

        await pilot.click(KeyBar, offset=(footer.index("? help") + 2, 0))  # the keys are buttons too
        await pilot.pause()
        assert isinstance(app.screen, HelpScreen)


@sync
async def test_a_field_takes_scientific_notation_and_e_minus_stay_out_of_the_app():
    app = make_app("gridworld")
    async with app.run_test(size=SMALL) as pilot:
        speed = app.speed
        field = app.screen.query_one("#hp-alpha")
        field.focus()
        await pilot.press("end", *["backspace"] * 8, "1", "e", "-", "3", "enter")
        assert await inspect(app, "agent.config.alpha") == 0.001
        assert field.value == "0.001"
        assert await inspect(app, "total_steps") == 0 and app.speed == speed  # e and - were typed, not run
        await pilot.press("escape", "e")  # out of the field, e is the episode key again
        assert (await idle_snapshot(app)).episodes == 1 == await inspect(app, "stats.episodes")


@pytest.mark.skipif("dqn" not in agents.ALGORITHMS, reason="the deep agents are not in this build")
@pytest.mark.parametrize("scene,algo,name", [("cartpole", "dqn", "double_dqn"),
                                             ("cartpole", "reinforce", "normalize_returns")])
@sync
async def test_true_false_settings_toggle_in_the_panel(scene, algo, name):
    app = make_app(scene, algo=algo)
    async with app.run_test(size=(120, 36)) as pilot:
        before = await inspect(app, f"agent.config.{name}")
        toggle = app.screen.query_one(f"#hp-{name}")
        assert toggle.value == before
        toggle.focus()
        await pilot.press("enter")
        assert await inspect(app, f"agent.config.{name}") is (not before)
        assert any(label == f"{name}={not before}" for _, label in app.session.snapshot.markers)
        await pilot.press("enter")
        assert await inspect(app, f"agent.config.{name}") is before
        assert toggle.value == before


@sync
async def test_help_screen_at_80_columns_keeps_each_key_on_its_line_and_shows_the_update_rule():
    app = make_app("gridworld")
    async with app.run_test(size=SMALL) as pilot:
        await pilot.press("question_mark")
        await pilot.pause()
        top = screen_text(app)
        assert "space  train/pause" in top
        assert "q-learning  " + agents.agent_class("q-learning").update_rule in top
        for widget in app.screen.query("*"):  # 24 rows hold only part of the keys: scroll down a little
            if widget.allow_vertical_scroll:
                widget.scroll_to(y=4, animate=False)
        await pilot.pause()
        text = screen_text(app)
        lines = text.splitlines()
        # A description too long for its column goes on under itself, never into the other column.
        row = next(i for i, line in enumerate(lines) if "[ ]  nudge the focused field" in line)
        column, start = lines[row].index("[ ]"), lines[row].index("nudge")
        words = " ".join(lines[row][start:].split("█")[0].split() + lines[row + 1][start:].split("█")[0].split())
        assert words.startswith("nudge the focused field down/up")
        assert not lines[row + 1][column:start].strip()  # the rest sits under the description itself
        assert "escape  leave a field" in text


@sync
async def test_scene_picker_at_80_columns_never_runs_a_name_into_its_title():
    app = make_app("gridworld")
    async with app.run_test(size=SMALL) as pilot:
        await pilot.press("c")
        await pilot.pause()
        names = bundled_names()
        longest = max(names, key=len)
        app.screen.query_one("#scenes").highlighted = names.index(longest)  # scrolled into view
        await pilot.pause()
        text = screen_text(app)
        shown = [name for name in names if re.search(rf"▊ {re.escape(name)} ", text)]
        assert longest in shown and len(shown) >= 5
        for name in shown:  # at least two spaces between a name and its title, whatever its length
            assert re.search(rf"▊ {re.escape(name)}  +{re.escape(load_scene(name).title[:12])}", text), name


@pytest.mark.parametrize("algo", list(agents.ALGORITHMS))
def test_every_algorithm_states_its_update_rule_in_one_line(algo):
    rule = agents.agent_class(algo).update_rule
    assert rule and "\n" not in rule  # one line (the help screen wraps a long one in place)
    assert "←" in rule or "=" in rule  # a formula, not a description


def test_update_rule_shows_under_the_algorithm_on_a_wide_terminal():
    # 80 columns have no room for it in the panel (the help screen has it); 120 do.
    async def run(size):
        app = make_app("cliff")
        async with app.run_test(size=size) as pilot:
            await pilot.pause()
            return screen_text(app)

    import asyncio

    wide, small = asyncio.run(run((120, 36))), asyncio.run(run(SMALL))
    rule = agents.agent_class("sarsa").update_rule
    assert rule[:30] in wide and rule[:30] not in small


def test_plot_range_holds_its_data_with_a_margin():
    low, high = padded_range([-600.0, -600.0, -600.0], rows=10)
    assert low < -600 < high and high - (-600) == pytest.approx(-600 - low)  # a flat line in the middle
    low, high = padded_range([-100.0, -13.0, -50.0], rows=10)
    assert low <= -100 - 87 / 8 and high >= -13 + 87 / 8  # at least a row of the 8 the data gets
    low, high = padded_range([0.0, 0.0])
    assert low == -high and high > 0  # all zero: still a range, 0 in the middle
    assert padded_range([]) is None and padded_range([float("nan")]) is None


@sync
async def test_equal_returns_and_the_solved_line_sit_inside_the_plot_not_on_its_edge():
    app = make_app("gridworld")  # solved at -8
    async with app.run_test(size=SMALL) as pilot:
        slot = app.screen.query_one("#plot")
        assert slot.plot is None and "no episode finished yet" in screen_text(app)  # no plotext yet
        slot.show(((1, 2, 3), (-100.0, -100.0, -100.0)), ())  # three episodes cut at the step limit
        await pilot.pause()
        await pilot.pause()
        rows = slot.plot.render().plain.splitlines()
        top = next(i for i, row in enumerate(rows) if "┌" in row)
        bottom = next(i for i, row in enumerate(rows) if "└" in row)
        canvas = rows[top + 1:bottom]
        line = [i for i, row in enumerate(canvas) if "⠤" in row or "⣀" in row or "⠉" in row]
        solved = [i for i, row in enumerate(canvas) if row.rstrip().endswith("┤") and "──" in row]
        assert line and solved and 0 < solved[0] < line[0] < len(canvas) - 1
        assert canvas[line[0]].lstrip().startswith("-100")  # the axis has the returns' own value


@sync
async def test_grid_colours_follow_the_theme():
    app = make_app("cliff")
    async with app.run_test(size=(120, 36)) as pilot:
        await pilot.pause()
        grid = app.screen.query_one("#grid")

        def cell_background(row: int, col: int) -> str:
            layout = grid.cells_on_screen()  # the row's middle line, where its glyphs are
            x = col * layout.w  # neighbours in one style share a segment: find the one under the cell
            for segment in grid.render_line(row * layout.h + (layout.h - 1) // 2):
                if x < segment.cell_length:
                    return segment.style.bgcolor.triplet.hex
                x -= segment.cell_length
            raise AssertionError(f"no cell {row},{col} on the line")

        dark_floor, dark_goal = cell_background(0, 0), cell_background(3, 11)
        assert dark_floor == app.get_css_variables()["panel"].lower()
        assert dark_goal == app.get_css_variables()["success"].lower()
        app.theme = "textual-light"
        await pilot.pause()
        await pilot.pause()
        light = app.get_css_variables()
        assert cell_background(0, 0) == light["panel"].lower() != dark_floor  # light grid on a light theme


@sync
async def test_cartpole_pole_is_drawn_at_its_angle_between_the_limits():
    from types import SimpleNamespace

    import numpy as np

    app = make_app("cartpole-tabular")
    async with app.run_test(size=(120, 36)):
        view = app.screen.query_one("#cartpole")

        def picture(theta: float) -> list[str]:
            view.show(SimpleNamespace(raw_obs=np.array([0.0, 0.0, theta, 0.0]), obs=None))
            return view.render().plain.splitlines()

        def pole_columns(rows: list[str]) -> list[int]:
            """Per braille row from the top, the columns of full-ish pole cells (3+ dots)."""
            cart = next(i for i, row in enumerate(rows) if "█████" in row)
            out = []
            for row in rows[1:cart]:
                cols = [c for c, ch in enumerate(row) if 0x2800 < ord(ch) <= 0x28FF and bin(ord(ch) - 0x2800).count("1") >= 3]
                out.append(sum(cols) / len(cols) if cols else None)
            return out

        upright, right, left = picture(0.0), picture(0.15), picture(-0.15)
        assert "ends: |θ| > 12°" in upright[0] and "|x| > 2.4" in upright[0]
        centre = upright[-3].index("█████") + 2
        assert all(c is not None and abs(c - centre) <= 0.5 for c in pole_columns(upright))
        top_right, top_left = pole_columns(right)[0], pole_columns(left)[0]
        assert top_right > centre + 1 and top_left < centre - 1  # leans the way θ says, by about as much
        assert abs((top_right - centre) - (centre - top_left)) <= 1
        # The ±12° limit lines: sparse dots on both sides of the upright pole, in the top rows.
        sparse = [c for c, ch in enumerate(upright[1]) if 0x2800 < ord(ch) <= 0x28FF and c != centre]
        assert any(c < centre for c in sparse) and any(c > centre for c in sparse)


@sync
async def test_the_algorithm_chooser_lists_every_fitting_algorithm_once_the_screen_is_up():
    app = make_app("gridworld")
    async with app.run_test(size=SMALL) as pilot:
        await pilot.pause()
        await pilot.pause()
        select = app.screen.query_one("#algo")
        listed = [str(option[1]) for option in select._options]  # noqa: SLF001
        assert listed == app.algorithms_for(app.session.scene) and "value-iteration" in listed
        assert select.value == "q-learning"


@pytest.mark.skipif("reinforce" not in agents.ALGORITHMS, reason="the deep agents are not in this build")
@sync
async def test_long_labels_at_80_columns_are_never_cut_inside_a_value():
    app = make_app("cartpole-reinforce")
    async with app.run_test(size=SMALL) as pilot:
        await pilot.press("n", "n")
        await app.settle()
        await pilot.pause()
        text = screen_text(app)
        # The step inspector breaks CartPole's long states between fields, never inside one.
        assert re.search(r"│ s \[[-+]\d\.\d\d( [-+]\d\.\d\d){3}\] ", text)
        assert re.search(r"│ s′ \[[-+]\d\.\d\d( [-+]\d\.\d\d){3}\] ", text)
        # A true/false setting with a long name: its label and its box on one line.
        assert re.search(r"norm\. return ▐X▌", text)


@pytest.mark.skipif("dqn" not in agents.ALGORITHMS, reason="the deep agents are not in this build")
@pytest.mark.parametrize("size", [SMALL, (120, 36)])
@sync
async def test_cartpole_dqn_values_panel_shows_every_action(size):
    app = make_app("cartpole")
    async with app.run_test(size=size) as pilot:
        await pilot.press("n")
        await app.settle()
        await pilot.pause()
        text = screen_text(app)
        rows = [line for line in text.splitlines() if re.search(r"│\s+(left|right)\s+-?\d", line)]
        assert [("left" in r, "right" in r) for r in rows] == [(True, False), (False, True)], text
        if size != SMALL:
            assert "Q(s, a) of the current state" in text  # the title where there is room


def test_a_grid_line_joins_neighbours_in_one_style_into_one_segment():
    from rich.style import Style

    from rlplay.tui.widgets.grid_cells import Cell, cell_line

    plain, wall, base = Style(bgcolor="blue"), Style(color="grey50"), Style()
    cells = [Cell("·", plain, None, plain, " "), Cell("·", plain, None, plain, " "),
             Cell("███", wall, None, wall, "█"), Cell("·", plain, None, plain, " ")]
    middle = cell_line(cells, 1, 3, 3, base)  # the glyphs' line
    assert [s.text for s in middle] == [" ·  · ", "███", " · "]
    assert [s.style for s in middle] == [base + plain, base + wall, base + plain]
    above = cell_line(cells, 0, 3, 3, base)  # fill only
    assert "".join(s.text for s in above) == " " * 6 + "███" + " " * 3 and len(above) == 3
