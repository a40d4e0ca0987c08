"""Wind and king's moves in grid scenes; the bundled ``windy`` scene is Sutton & Barto's Example 6.5."""

from __future__ import annotations

import statistics

import exact
import numpy as np
import pytest

from rlplay.core.envs import GridWorld
from rlplay.core.errors import SceneError
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import KING, load_scene, parse_scene

WINDY_ENV = '''
title = "w"
description = "d"
[env]
kind = "grid"
step_reward = -1.0
{extra}
map = """
..........
..........
..........
S......G..
..........
..........
..........
"""
[agent]
algo = "sarsa"
'''


def windy(extra: str = 'wind = [0, 0, 0, 1, 1, 1, 2, 2, 1, 0]') -> GridWorld:
    return GridWorld(parse_scene(WINDY_ENV.format(extra=extra), source="w.toml", name="w"))


def cell(env: GridWorld, s: int) -> tuple[int, int]:
    return divmod(s, env.ncols)


def outcomes(env: GridWorld, row: int, col: int, action: str) -> list[tuple[float, tuple[int, int]]]:
    return [(p, cell(env, s2)) for p, s2, _, _ in env.P[row * env.ncols + col][env.action_names.index(action)]]


def test_the_wind_of_the_column_moved_from_pushes_up():
    env = windy()
    assert outcomes(env, 3, 6, "right") == [(1.0, (1, 7))]  # column 6 blows 2
    assert outcomes(env, 4, 7, "left") == [(1.0, (2, 6))]  # column 7 blows 2 too
    assert outcomes(env, 4, 8, "left") == [(1.0, (3, 7))]  # column 8 blows 1: onto the goal
    assert outcomes(env, 3, 2, "right") == [(1.0, (3, 3))]  # column 2 is calm
    assert outcomes(env, 1, 6, "up") == [(1.0, (0, 6))]  # the top edge stops it
    _, _, reward, terminated = env.P[4 * 10 + 8][env.action_names.index("left")][0]
    assert reward == -1.0 and terminated


def test_wind_stops_under_a_wall():
    scene = parse_scene(WINDY_ENV.format(extra='wind = [0, 0, 0, 1, 1, 1, 3, 2, 1, 0]').replace(
        "..........\n..........\n..........\nS", "..........\n.......#..\n..........\nS"), source="w.toml", name="w")
    env = GridWorld(scene)
    assert outcomes(env, 3, 6, "right") == [(1.0, (2, 7))]  # pushed 3, stopped by the wall at (1, 7)


def test_stochastic_wind_varies_by_one_a_third_of_the_time_each():
    env = windy('wind = [0, 0, 0, 1, 1, 1, 2, 2, 1, 0]\nstochastic_wind = true')
    assert sorted(outcomes(env, 3, 6, "right")) == [(1 / 3, (0, 7)), (1 / 3, (1, 7)), (1 / 3, (2, 7))]
    assert sorted(outcomes(env, 3, 3, "right")) == [(1 / 3, (1, 4)), (1 / 3, (2, 4)), (1 / 3, (3, 4))]
    assert outcomes(env, 3, 1, "right") == [(1.0, (3, 2))]  # no wind, nothing random
    for s in env.P:
        for out in env.P[s].values():
            assert sum(p for p, *_ in out) == pytest.approx(1.0)


def test_kings_moves_have_eight_actions_and_a_ninth_that_stays():
    king = windy('wind = [0, 0, 0, 1, 1, 1, 2, 2, 1, 0]\nmoves = "king"')
    assert king.action_space.n == 8 and king.action_names == KING
    assert outcomes(king, 3, 1, "up-right") == [(1.0, (2, 2))]
    assert outcomes(king, 3, 5, "down-left") == [(1.0, (3, 4))]  # down one, the wind of column 5 up one
    assert outcomes(king, 6, 0, "down-left") == [(1.0, (6, 0))]  # the corner stops it
    stay = windy('wind = [0, 0, 0, 1, 1, 1, 2, 2, 1, 0]\nmoves = "king+stay"')
    assert stay.action_space.n == 9 and stay.action_names[-1] == "stay"
    assert outcomes(stay, 3, 6, "stay") == [(1.0, (1, 6))]  # only the wind moves it
    assert outcomes(stay, 3, 0, "stay") == [(1.0, (3, 0))]


def test_the_exact_optimum_reads_wind_and_kings_moves_from_P():
    # Example 6.5: 15 steps; Exercise 6.9: king's moves make it 7, and a ninth action does not help.
    for extra, best in (("", -15.0), ('moves = "king"', -7.0), ('moves = "king+stay"', -7.0)):
        env = windy('wind = [0, 0, 0, 1, 1, 1, 2, 2, 1, 0]\n' + extra)
        assert exact.optimum(exact.dense(env.P), horizon=100).values[env.start_state] == best, extra
    lucky = windy('wind = [0, 0, 0, 1, 1, 1, 2, 2, 1, 0]\nstochastic_wind = true\nmoves = "king"')
    value = exact.optimum(exact.dense(lucky.P), horizon=200).values[lucky.start_state]
    assert -15.0 < value < -7.0  # random gusts cost king's moves some steps


@pytest.mark.parametrize("extra, field, words", [
    ("wind = [0, 1, 2]", "env.wind", "one number per column (10), got 3"),
    ("wind = [0, 0, 0, 1, -1, 1, 2, 2, 1, 0]", "env.wind", "whole numbers from 0 to 7"),
    ("wind = [0, 0, 0, 1, 1.5, 1, 2, 2, 1, 0]", "env.wind", "whole numbers"),
    ("wind = [0, 0, 0, 1, 1, 1, 9, 2, 1, 0]", "env.wind", "the map's height"),
    ("stochastic_wind = true", "env.stochastic_wind", "needs env.wind"),
    ('moves = "queen"', "env.moves", "one of four, king, king+stay"),
    ('moves = "king"\nactions = ["up", "right", "down", "left"]', "env.actions", 'only for moves = "four"'),
    ('moves = "king"\nslip = 0.2', "env.slip", 'only for moves = "four"'),
])
def test_bad_wind_and_moves_get_one_clear_line(extra, field, words):
    with pytest.raises(SceneError) as info:
        parse_scene(WINDY_ENV.format(extra=extra), source="w.toml", name="w")
    assert info.value.field == field and words in info.value.message, str(info.value)
    assert str(info.value).startswith(f"w.toml: {field}: ")


def test_value_iteration_finds_the_15_step_path():
    session = Session(load_scene("windy"), algo="value-iteration", params={"gamma": 1.0})
    while not session.agent.converged:
        session.agent.sweep()
    env = session.env.unwrapped
    state, path = env.start_state, []
    while len(path) < 100:
        _, state, _, terminated = env.P[state][session.agent.greedy(state)][0]
        path.append(cell(env, state))
        if terminated:
            break
    assert len(path) == 15 and path[-1] == (3, 7)
    assert session.agent.v[env.start_state] == -15.0


def test_sarsa_completes_about_170_episodes_in_8000_steps():
    # Figure 6.3: about 170. Over 20 seeds drawn at random this preset gave 136–178 (median ~160),
    # with ties between equal action values broken by the first action or at random alike.
    counts = []
    for seed in range(20):
        session = Session(load_scene("windy"), seed=seed)
        session.run(steps=8000)
        counts.append(session.stats.episodes)
    assert all(125 <= n <= 195 for n in counts), counts
    assert 150 <= statistics.median(counts) <= 180, counts
    # The first episode is the long one: the wind and no knowledge.
    first = Session(load_scene("windy"), seed=0)
    first.run(episodes=1)
    assert first.total_steps > 200


def test_the_grid_view_model_has_no_wind_where_none_is_given():
    env = windy("")
    assert env.spec_grid.wind is None
    assert outcomes(env, 3, 6, "right") == [(1.0, (3, 7))]
    assert np.all([len(out) == 1 for s in env.P for out in env.P[s].values()])
