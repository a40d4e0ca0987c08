"""The vectorised optimum (rlplay.core.optimum.solve) against the solver it replaced, kept as an
oracle in tests/support/optimum_reference.py: the same V*, Q*, optimal actions, reachable states
and best return, to the bit, on every bundled grid world, slippery ice and a generated maze."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from optimum_reference import solve_reference

from rlplay.core import optimum
from rlplay.core.envs import GridWorld
from rlplay.core.run.greedy import EVAL_CAP
from rlplay.core.world.mazes import open_maze_scene
from rlplay.core.world.scenes import bundled_names, load_scene


def _grid(scene) -> tuple:
    env = GridWorld(scene)
    start = np.zeros(len(env.P))
    start[env.start_state] = 1.0
    return env.P, start, env.max_steps or EVAL_CAP


WORLDS = {name: (lambda name=name: _grid(load_scene(name))) for name in bundled_names() if load_scene(name).is_grid}
WORLDS["open-maze-20"] = lambda: _grid(open_maze_scene(20))
WORLDS["open-maze-20-walls-40"] = lambda: _grid(open_maze_scene(20, walls=0.4, seed=3))
for gym_id in ("FrozenLake-v1", "FrozenLake8x8-v1", "CliffWalking-v1"):
    WORLDS[gym_id] = lambda gym_id=gym_id: (gym.make(gym_id).unwrapped.P, gym.make(gym_id).unwrapped.initial_state_distrib, 100)


@pytest.mark.parametrize("gamma", [0.9, 0.99, 1.0])
@pytest.mark.parametrize("name", sorted(WORLDS))
def test_the_same_optimum_to_the_bit(name, gamma):
    model, start, horizon = WORLDS[name]()
    new, old = optimum.solve(model, start, gamma, horizon), solve_reference(model, start, gamma, horizon)
    for field in ("values", "q", "optimal", "reachable", "start"):
        assert getattr(new, field).tobytes() == getattr(old, field).tobytes(), field
    assert (new.best_return, new.converged, new.horizon) == (old.best_return, old.converged, old.horizon)


def test_a_short_step_limit_is_not_cut_short():
    """The early stop of the step-limited return only ever stops once nothing changes: a step limit
    shorter than the way to the goal still gives the limit's return."""
    model, start, _ = _grid(open_maze_scene(20))
    for horizon in (1, 5, 37, 38, 39):
        assert optimum.solve(model, start, 0.99, horizon).best_return == solve_reference(model, start, 0.99, horizon).best_return


def test_stop_is_heard_in_both_phases():
    model, start, horizon = _grid(open_maze_scene(20))
    calls = []
    assert optimum.solve(model, start, 0.99, horizon, stop=lambda: calls.append(1) or len(calls) > 50) is None
    assert len(calls) == 51  # value iteration takes ~38 sweeps here: the 51st check is in the step-limited part
