"""Example 3.5's gridworld: teleport cells and the bump reward in the scene format, and the values
of Figures 3.2 and 3.5 from the DP agents against an exact linear solve of the same model."""

from __future__ import annotations

import numpy as np
import pytest

from rlplay.core.envs import GridWorld
from rlplay.core.errors import SceneError
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene, parse_scene

WORLD = '''\
title = "T"
description = "d"
max_steps = 20

[env]
kind = "grid"
bump_reward = -1.0
continuing = true
map = """
SA.
..."""

[env.legend]
A = {{ type = "floor", reward = 10, on_enter = "teleport"{target} }}

[agent]
algo = "value-iteration"
gamma = 0.9
'''


def test_teleport_cell_sends_every_action_to_its_target_and_bump_pays():
    env = GridWorld(parse_scene(WORLD.format(target=", target = [2, 3]"), "t.toml", "t"))
    for a in range(4):
        assert env.P[1][a] == [(1.0, 5, 10.0, False)]  # A (row 1, column 2) → row 2, column 3
    assert env.P[0][0] == [(1.0, 0, -1.0, False)]  # up from the corner: off the grid, stays, −1
    assert env.P[0][1] == [(1.0, 1, 0.0, False)]  # entering A itself pays the step reward


@pytest.mark.parametrize("target, field, words", [
    ("", "env.legend.A.target", "missing"),
    (", target = [3, 1]", "env.legend.A.target", "off the map"),
    (", target = [1, 1, 1]", "env.legend.A.target", "[row, column]"),
    (", target = [1, 2]", "env.legend.A.target", "expected a cell one can stand on"),
])
def test_bad_teleport_targets_name_the_field(target, field, words):
    with pytest.raises(SceneError) as err:
        parse_scene(WORLD.format(target=target), "t.toml", "t")
    assert err.value.field == field and words in err.value.message


def test_continuing_world_needs_a_step_limit_and_target_needs_teleport():
    with pytest.raises(SceneError) as err:
        parse_scene(WORLD.format(target=", target = [2, 3]").replace("max_steps = 20\n", ""), "t.toml", "t")
    assert err.value.field == "max_steps"
    text = WORLD.format(target=", target = [2, 3]").replace('on_enter = "teleport"', 'on_enter = "none"')
    with pytest.raises(SceneError) as err:
        parse_scene(text, "t.toml", "t")
    assert err.value.field == "env.legend.A.target" and "only for" in err.value.message


def exact_values(env: GridWorld, gamma: float, policy: np.ndarray | None) -> np.ndarray:
    """V of a policy by one linear solve, or V* by value iteration on dense arrays."""
    n, k = env.observation_space.n, env.action_space.n
    P, R = np.zeros((n, k, n)), np.zeros((n, k))
    for s in range(n):
        for a in range(k):
            for p, s2, r, _ in env.P[s][a]:
                P[s, a, s2] += p
                R[s, a] += p * r
    if policy is not None:
        return np.linalg.solve(np.eye(n) - gamma * np.einsum("sa,sat->st", policy, P), (policy * R).sum(axis=1))
    v = np.zeros(n)
    for _ in range(2000):
        v = (R + gamma * P @ v).max(axis=1)
    return v


@pytest.mark.parametrize("algo", ["policy-evaluation", "value-iteration"])
def test_figures_3_2_and_3_5_match_the_exact_values(algo):
    scene = load_scene("grid-3-5")
    session = Session(scene, algo=algo, seed=0)
    session.run(steps=400, publish_hz=0)
    assert session.agent.converged
    env = GridWorld(scene)
    random = np.full((25, 4), 0.25) if algo == "policy-evaluation" else None
    exact = exact_values(env, 0.9, random)
    assert np.allclose(session.agent.view(None).values, exact, atol=1e-6)


def test_the_editor_opens_grid_3_5_keeps_its_teleports_and_names_a_broken_target():
    from rlplay.core.world.editing import SceneDraft

    draft = SceneDraft.open("grid-3-5")
    assert draft.problem is None and draft.cell(0, 1).on_enter == "teleport"
    draft.paint(2, 2, "wall")  # an ordinary edit elsewhere: still valid, A still sends to A'
    assert draft.problem is None and draft.scene.env.legend["A"].target == (4, 1)
    draft.paint(4, 1, "wall")  # A' walled over: the target names itself
    assert draft.problem is not None and draft.problem.field == "env.legend.A.target"
    draft.undo()
    assert draft.problem is None
