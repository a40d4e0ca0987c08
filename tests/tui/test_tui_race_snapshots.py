"""The race screen at 80×24 and 120×36: pictures (compared with tests/tui/__snapshots__/), and
what they must show checked on the widgets themselves: no panel over another, every table
header whole, the footer's help and quit."""

from __future__ import annotations

import pytest
from textual.geometry import Region
from tui_support import sync

from rlplay.core.world.scenes import parse_scene

WIDE = (120, 36)
SMALL = (80, 24)

# The cliff pinned: a race's picture is of the app, not of the bundled preset.
CLIFF = parse_scene('''
title = "Cliff walking"
description = "Sutton & Barto, Example 6.6."
seed = 0

[env]
kind = "grid"
step_reward = -1.0
map = """
............
............
............
SCCCCCCCCCCG
"""

[agent]
algo = "sarsa"
epsilon = 0.1
alpha = 0.5
gamma = 1.0

[train]
episodes = 500
solved = -17.0
''', source="test", name="cliff-test")


def race_app(seeds: tuple[int, ...] = (0, 1, 2)):
    """SARSA against Q-learning on the pinned cliff."""
    from rlplay.core.race.contestants import contestants
    from rlplay.core.run.session import Session
    from rlplay.core.sweep.grid import SweepSpec
    from rlplay.tui.app import RlplayApp

    field = contestants(SweepSpec.from_scene(CLIFF, algos=("sarsa", "q-learning"), seeds=seeds))
    return RlplayApp(Session(CLIFF), deterministic=True, race=field, race_workers=2)


def hand_episodes(n: int):
    async def run_before(pilot) -> None:
        await pilot.pause()
        for _ in range(n):
            await pilot.press("e")
            pilot.app.race.settle()
        # Even with no episode: until the workers' first update the worlds draw no agent.
        pilot.app.race.settle()
        pilot.app.screen.poll(force=True)
        await pilot.pause()

    return run_before


def test_race_on_the_cliff_after_hand_episodes(snap_compare):
    """SARSA against Q-learning, 3 seeds each, 30 episodes by hand: the plot's bands and legend."""
    assert snap_compare(race_app(), terminal_size=WIDE, run_before=hand_episodes(30))


def test_race_after_hand_episodes_at_80x24(snap_compare):
    assert snap_compare(race_app(), terminal_size=SMALL, run_before=hand_episodes(30))


@pytest.mark.parametrize("size", [SMALL, WIDE], ids=["80x24", "120x36"])
def test_race_before_any_episode(snap_compare, size):
    # The empty plot says so in words, inside a whole frame.
    assert snap_compare(race_app(), terminal_size=size, run_before=hand_episodes(0))


def text_of(widget) -> str:
    """The widget's lines as drawn on the screen, border and all."""
    return "\n".join(strip.text for strip in widget.render_lines(Region(0, 0, *widget.outer_size)))


def check_fits(screen, size: tuple[int, int]) -> None:
    """No panel over another or off the screen, every frame whole, the table's headers whole, help and quit shown."""
    from rlplay.core.race.table import SHORT_HEADER, TABLE_HEADER
    from rlplay.tui.widgets.key_bar import KeyBar

    panels = ["#world-0", "#world-1", "#race-settings", "#race-plot", "#race-table"]
    regions = {name: screen.query_one(name).region for name in panels}
    width, height = size
    for name, region in regions.items():  # whole, on screen, not covered by the footer
        assert region.right <= width and region.bottom <= height - 1 and region.area > 0, (name, region)
    for i, a in enumerate(panels):
        for b in panels[i + 1:]:
            assert not regions[a].overlaps(regions[b]), (a, regions[a], b, regions[b])
    for name in panels:  # every frame whole: its corners and both sides on every line
        lines = text_of(screen.query_one(name)).splitlines()
        assert lines[0][0] + lines[0][-1] + lines[-1][0] + lines[-1][-1] == "╭╮╰╯", (name, lines)
        assert all(line[0] == line[-1] == "│" for line in lines[1:-1]), (name, lines)
    table = text_of(screen.query_one("#race-table"))
    header = table.splitlines()[1].strip("│ ").split()
    assert header == " ".join(TABLE_HEADER if size == WIDE else SHORT_HEADER).split(), table
    footer = text_of(screen.query_one(KeyBar))
    assert "? help" in footer and "q quit" in footer, footer
    assert screen.max_scroll_y == 0  # nothing below the screen's edge


@pytest.mark.parametrize("sizes", [(SMALL, WIDE), (WIDE, SMALL)], ids=["80x24-then-120x36", "120x36-then-80x24"])
@sync
async def test_the_race_screen_fits_at_small_and_wide_sizes_and_after_a_resize(sizes):
    from rlplay.tui.screens.race import RaceScreen

    app = race_app(seeds=(0, 1))
    async with app.run_test(size=sizes[0]) as pilot:
        await hand_episodes(3)(pilot)
        assert isinstance(app.screen, RaceScreen)
        check_fits(app.screen, sizes[0])
        await pilot.resize_terminal(*sizes[1])
        await pilot.pause()
        check_fits(app.screen, sizes[1])
        # The figure drawn anew to the new width, paused as it is: its own frame's corner by the panel's edge.
        top = next(line for line in text_of(app.screen.query_one("#race-plot")).splitlines() if "┌" in line)
        assert top.rindex("┐") >= sizes[1][0] - 3, top
