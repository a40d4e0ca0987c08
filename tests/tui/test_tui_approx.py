"""The function-approximation worlds in the playground: each draws its picture, Mountain Car's
cost-to-go map follows the agent while it trains, and a drawing's size never grows."""

from __future__ import annotations

import pytest
from tui_support import make_app, sync, wait_for

from rlplay.tui.widgets.approx_views import MountainCarView, RandomWalkView, ShortCorridorView


def lines(widget) -> list[str]:
    return widget.render().plain.rstrip("\n").split("\n")


@sync
async def test_mountain_car_cost_to_go_updates_while_training():
    app = make_app("mountain-car")
    async with app.run_test(size=(120, 36)) as pilot:
        view = app.screen.query_one("#approx", MountainCarView)
        await wait_for(pilot, lambda: view._surface is not None)
        before = lines(view)
        assert "cost-to-go −max q̂ after 0 episodes: 0" in "\n".join(before)
        await pilot.press("space")
        await wait_for(pilot, lambda: app.session.snapshot.episodes >= 1, timeout=30)
        await pilot.press("space")
        await wait_for(pilot, lambda: view._episodes >= 1)
        after = lines(view)
        assert after != before and len(after) == len(before)  # the map changed, its size did not
        assert view._surface.shape == (20, 40) and view._surface.max() > 0


@pytest.mark.parametrize("scene, cls, words", [
    ("random-walk-1000", RandomWalkView, "√VE against the true values"),
    ("short-corridor", ShortCorridorView, "π(right) 0.050: worth -82.11 (exact)"),
])
@sync
async def test_prediction_and_corridor_views_draw(scene, cls, words):
    app = make_app(scene)
    async with app.run_test(size=(120, 36)) as pilot:
        view = app.screen.query_one("#approx", cls)
        await wait_for(pilot, lambda: words in view.render().plain)
        assert view.size.height >= 8  # laid out at its full height inside the world panel
