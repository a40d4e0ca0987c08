"""The greedy path read from the model: where it ends, and the loop found on a hand-made Q-table."""

import numpy as np

from rlplay.core.envs import make_env
from rlplay.core.run.greedy_path import agent_path, greedy_path, grid_kind
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

UP, RIGHT, DOWN, LEFT = range(4)


def cliff_session() -> Session:
    return Session(load_scene("cliff"), algo="q-learning")


def test_a_hand_made_looping_q_table_is_found_and_described():
    session = cliff_session()
    q = np.zeros((48, 4))
    q[36, UP] = 1  # start (3, 0): up to (2, 0), then right twice, up, left twice, down: a 6-cell ring
    for s in (24, 25):
        q[s, RIGHT] = 1
    q[26, UP] = 1
    for s in (14, 13):
        q[s, LEFT] = 1
    q[12, DOWN] = 1
    session.agent.load_state_dict({"q_table": q})
    path = agent_path(session.env, session.agent, cap=100)
    assert path.end == "loop"
    assert path.cells[:8] == (36, 24, 25, 26, 14, 13, 12, 24)
    assert path.loop == (24, 25, 26, 14, 13, 12) and path.loop_from == 1
    assert path.describe() == "greedy policy loops: 6 cells from step 1"


def test_the_optimal_cliff_path_ends_at_the_goal_in_13_steps():
    session = cliff_session()
    q = np.zeros((48, 4))
    q[36, UP] = 1
    q[24:35, RIGHT] = 1
    q[35, DOWN] = 1
    session.agent.load_state_dict({"q_table": q})
    path = agent_path(session.env, session.agent, cap=100)
    assert (path.end, path.steps, path.goal_probability) == ("goal", 13, None)
    assert path.describe() == "greedy path: goal in 13 steps"


def test_the_step_cap_ends_a_walk_that_has_not_looped_yet():
    session = cliff_session()
    q = np.zeros((48, 4))
    q[36, UP] = 1
    q[24:35, RIGHT] = 1
    session.agent.load_state_dict({"q_table": q})
    path = agent_path(session.env, session.agent, cap=5)
    assert (path.end, path.steps) == ("cap", 5)


def test_slippery_path_is_the_most_likely_one_and_the_goal_chance_is_exact():
    env = make_env(load_scene("frozenlake"), discrete_obs=True)
    model = env.unwrapped.P
    actions = [1] * 16  # always "down" on FrozenLake's 4x4 (0 left, 1 down, 2 right, 3 up)
    path = greedy_path(model, actions, 0, 100, grid_kind(env))
    # The most likely outcome of "down" from (0, 0) is down (1/3 each way, the first listed wins a tie).
    assert path.cells[1] in (0, 4, 1)
    # Monte Carlo over the real env agrees with the exact chance within 4 standard errors.
    rng_hits, n = 0, 4000
    for seed in range(n):
        env.reset(seed=seed)
        for _ in range(100):
            s, r, term, trunc, _ = env.step(actions[env.unwrapped.s])
            if term or trunc:
                rng_hits += r > 0
                break
    estimate = rng_hits / n
    p = path.goal_probability
    assert p is not None and abs(estimate - p) < 4 * np.sqrt(p * (1 - p) / n) + 1e-9
