"""Worlds drawn to fit their panel: the cells' size at several terminal sizes, and the agent, the
arrows and the editor's cursor where they belong at every scale; a big world still follows the agent."""

from __future__ import annotations

import pytest
from tui_support import make_app, pressed, sync

from rlplay.core.world.editing import SceneDraft
from rlplay.core.world.mazes import open_maze_scene
from rlplay.tui.app import editor_app
from rlplay.core.run.jobs import Job
from rlplay.tui.widgets.grid_cells import ARROWS
from rlplay.tui.widgets.grid_view import window
from rlplay.tui.widgets.map_editor import MapEditor
from rlplay.tui.widgets.sizing import MAX_CELL_WIDTH, cell_size

SIZES = [(80, 24), (120, 36), (200, 60)]


def lines_of(widget) -> list[str]:
    return [widget.render_line(y).text for y in range(widget.size.height)]


def test_cell_size_fills_the_width_up_to_a_readable_maximum_and_looks_square():
    assert cell_size(4, 12, 150, 40) == (12, 6)  # the cliff in a 200-column terminal's panel
    assert cell_size(4, 12, 38, 10) == (3, 1)  # at 80×24: as before
    assert cell_size(4, 4, 400, 400) == (MAX_CELL_WIDTH, MAX_CELL_WIDTH // 2)
    assert cell_size(4, 12, 150, 6) == (12, 1)  # short of height: wide cells, one line each
    assert cell_size(120, 120, 70, 20) == (1, 1)  # bigger than its panel: a character a cell
    assert cell_size(4, 12, 150, None) == (3, 1)  # a panel of no fixed height (a race): compact
    assert cell_size(4, 4, 38, 4, numbers=True) == (9, 2)  # a value over the arrows needs two lines


@pytest.mark.parametrize("size", SIZES)
@sync
async def test_the_cliff_fills_its_panel_and_the_agent_and_arrows_sit_in_their_cells(size):
    app = make_app("cliff")
    async with app.run_test(size=size) as pilot:
        await app.settle()
        app.engine.submit(Job("call", command="train_for", args=(20,)))
        await app.settle()
        for _ in range(3):  # a few steps into an episode: the agent off the start cell
            await pilot.press("n")
            await app.settle()
        await pilot.pause()
        grid = app.screen.query_one("#grid")
        layout = grid.cells_on_screen()
        panel_width = grid.parent.size.width
        assert layout.w == min(panel_width // 12, MAX_CELL_WIDTH) and layout.cols == 12 and layout.rows == 4
        assert panel_width - 12 * layout.w < 12  # the world fills its panel's width
        if size == (200, 60):
            assert (layout.w, layout.h) == (12, 6)
        snap = app.session.snapshot
        lines = lines_of(grid)
        w, h = layout.w, layout.h
        middle = (h - 1) // 2
        row, col = divmod(int(snap.obs), 12)
        agent = [(y, x) for y, line in enumerate(lines) for x, ch in enumerate(line) if ch == "●"]
        assert agent[0] == (row * h + middle, col * w + (w - 1) // 2)  # the first ●: the map's, the legend's after it
        names = app.session.env.unwrapped.action_names
        greedy = snap.view.greedy.reshape(4, 12)
        for r, c in [(0, 0), (1, 5), (2, 11)]:
            if (r, c) != (row, col):
                cell = lines[r * h + middle][c * w:(c + 1) * w]
                assert cell.strip() == ARROWS[names[greedy[r, c]]], (r, c, cell)
        for line in range(h):  # the cell's other lines are blank: the arrow appears once
            if line != middle:
                assert lines[line][:w].strip() == ""


@sync
async def test_values_written_on_cells_stay_over_their_arrows_in_a_big_panel():
    app = make_app("dp-gridworld")
    async with app.run_test(size=(200, 60)) as pilot:
        await pressed(pilot, "e")
        grid = app.screen.query_one("#grid")
        layout = grid.cells_on_screen()
        assert layout.w >= 7 and layout.h >= 3
        lines = lines_of(grid)
        values = app.session.snapshot.view.values
        top = (layout.h - 2) // 2
        cell = lines[top][layout.w:2 * layout.w]  # row 0, column 1: its value, its arrows under it
        assert float(cell) == pytest.approx(float(values[1]), abs=0.006)
        assert lines[top + 1][layout.w:2 * layout.w].strip() in ("←", "↓←", "←↓", "+")


@sync
async def test_v_lays_the_grid_out_again_only_when_its_cells_change_size():
    for size, resized in (((80, 24), True), ((120, 36), False)):  # at 80x24 the values need a second line a cell
        app = make_app("dp-gridworld")
        async with app.run_test(size=size) as pilot:
            await pressed(pilot, "e")
            grid = app.screen.query_one("#grid")
            before = grid.size
            layouts = []
            refresh = grid.refresh
            grid.refresh = lambda *regions, **kw: (layouts.append(kw.get("layout", False)), refresh(*regions, **kw))[1]
            await pilot.press("v")
            await pilot.pause()
            assert layouts[0] == resized and (grid.size != before) == resized, size
            assert grid.size == grid._content_size(grid.cells_on_screen())  # laid out at the size it draws
            assert "values off" in grid.render_line(grid.size.height - 1).text


@sync
async def test_a_world_bigger_than_its_panel_follows_the_agent_one_character_a_cell():
    app = make_app(open_maze_scene(60))
    async with app.run_test(size=(200, 60)) as pilot:
        await app.settle()
        app.engine.submit(Job("call", command="train_for", args=(None, 5_000)))
        await app.settle()
        await app.settle()
        await pilot.pause()
        grid = app.screen.query_one("#grid")
        layout = grid.cells_on_screen()
        assert (layout.w, layout.h) == (2, 1) and layout.rows < 60  # 60 columns fit 150, the rows do not
        row, col = divmod(int(app.session.snapshot.obs), 60)
        top = window(row, layout.rows, 60)
        lines = lines_of(grid)
        agent = next((y, x) for y, line in enumerate(lines) for x, ch in enumerate(line) if ch == "●")
        assert agent == (row - top, col * 2)


@pytest.mark.parametrize("size", [(80, 24), (200, 60)])
@sync
async def test_the_editor_grows_its_cells_and_its_cursor_and_clicks_land_on_the_right_cell(size):
    draft = SceneDraft.open("cliff")
    app = editor_app(draft, deterministic=True)
    async with app.run_test(size=size) as pilot:
        await pilot.press("right", "right", "down")
        editor = app.screen.query_one(MapEditor)
        w, h = editor.cell_shape()
        assert (w, h) == ((3, 1) if size == (80, 24) else (w, w // 2)) and (size == (80, 24) or w > 3)
        lines = editor.render().plain.splitlines()
        i, j = editor.cursor
        assert (i, j) == (1, 2)
        for line in range(h):  # brackets round the cursor's cell, on every line of it
            text = lines[i * h + line][j * w:(j + 1) * w]
            assert text[0] == "[" and text[-1] == "]", (line, text)
        assert lines[3 * h + (h - 1) // 2][11 * w:12 * w].strip() == "G"
        await pilot.click(editor, offset=(5 * w + w - 1, 3 * h - 1))  # the far corner of row 2, column 5
        assert editor.cursor == (2, 5)


@sync
async def test_cartpole_is_drawn_in_proportion_to_its_panel():
    shapes = {}
    for size in [(80, 24), (200, 60)]:
        app = make_app("cartpole")
        async with app.run_test(size=size) as pilot:
            await pressed(pilot, "n")
            view = app.screen.query_one("#cartpole")
            lines = view.render().plain.splitlines()
            track = [line for line in lines if "┴" in line][-1]  # the first: the legend that names ┴
            cart = [line.count("█") for line in lines if "█" in line]
            shapes[size] = (view.size.height, track.rindex("┴") - track.index("┴"), cart)
            assert view.size.height <= view.parent.parent.size.height // 2  # the plot keeps its half
    (small_height, small_track, small_cart), (big_height, big_track, big_cart) = shapes[(80, 24)], shapes[(200, 60)]
    assert big_height > small_height and big_track > 3 * small_track and small_cart == [5]  # at 80×24: as before
    assert len(big_cart) > 1 and big_cart[0] == pytest.approx(big_track * 0.4 / 4.8, abs=2)  # gymnasium's 0.4 m cart on 4.8 m
