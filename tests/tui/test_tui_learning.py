"""DQN's gradient round in the playground: the status bar counts it through while the world waits."""

from __future__ import annotations

from tui_support import make_app, sync, wait_for

from rlplay.tui.widgets.status_bar import StatusBar

# Long rounds on a small network: 400 gradient steps every 64 env steps, a round far longer than
# the worker's publish period (1/30 s).
PARAMS = {"hidden_units": 16, "learning_starts": 64, "train_freq": 64, "gradient_steps": 400, "exploration_steps": 200}


@sync
async def test_the_status_bar_counts_a_gradient_round_through_while_it_runs():
    app = make_app("cartpole", algo="dqn", params=PARAMS, seed=3)
    seen: list[str] = []
    async with app.run_test(size=(120, 36)) as pilot:
        await app.settle()
        app.toggle_training()

        def counting() -> bool:
            """one round (one step count) shown at two points of its 400 gradient steps"""
            shown = app.screen.query_one(StatusBar).render().plain
            if "learning " in shown:
                steps = shown.split("Steps ")[1].split()[0]
                seen.append((steps, int(shown.split("learning ")[1].split("/")[0])))
            return any(len({k for s, k in seen if s == steps}) > 1 for steps, _ in seen)
        await wait_for(pilot, counting, timeout=30)
        app.pause()
        await app.settle()
        assert "learning" not in app.screen.query_one(StatusBar).render().plain  # paused between rounds: no round shown
    assert all(0 < k < 400 for _, k in seen)
