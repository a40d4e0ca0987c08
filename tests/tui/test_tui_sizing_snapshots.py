"""Screenshots of worlds drawn to fit a big terminal (200 × 60): the cliff's cells 12 × 6, CartPole
in proportion. Seeded, training off, driven by hand: the same on any machine."""

from __future__ import annotations

from tui_support import make_app

from rlplay.core.world.scenes import parse_scene

BIG = (200, 60)

# Pinned here, not read from scenes/: these pictures are of the drawing, not of a preset.
POLE = parse_scene("""
title = "CartPole"
description = "The pole on its cart, drawn big."
seed = 3

[env]
kind = "gym"
id = "CartPole-v1"

[agent]
algo = "reinforce-linear"
""", source="test", name="cartpole-big")


def hand(*pressed: str):
    async def run_before(pilot) -> None:
        await pilot.pause()
        await pilot.app.settle()  # the optimum, found when the app opens
        for key in pressed:
            await pilot.press(key)
            await pilot.app.settle()
        await pilot.pause()

    return run_before


def test_the_cliff_fills_a_big_terminal(snap_compare):
    assert snap_compare(make_app("cliff"), terminal_size=BIG, run_before=hand(*["e"] * 12, "n", "n"))


def test_the_optimum_marks_on_big_cells(snap_compare):
    assert snap_compare(make_app("cliff"), terminal_size=BIG, run_before=hand(*["e"] * 12, "o"))


def test_cartpole_in_proportion_in_a_big_terminal(snap_compare):
    assert snap_compare(make_app(POLE), terminal_size=BIG, run_before=hand("n", "n", "n", "n", "n"))
