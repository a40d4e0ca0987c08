"""The exact optimum of model worlds (rlplay.core.optimum) and how the agents compare with it."""

from __future__ import annotations

import exact
import gymnasium as gym
import numpy as np
import pytest

from rlplay.core import optimum
from rlplay.core.envs import GridWorld, make_env
from rlplay.core.run.greedy import EVAL_CAP
from rlplay.core.run.session import Session
from rlplay.core.run.training import RunSpec, run_training
from rlplay.core.world.mazes import open_maze_map, open_maze_scene
from rlplay.core.world.scenes import bundled_names, load_scene

GRID_SCENES = [name for name in bundled_names() if load_scene(name).is_grid]


def fresh_seeds(n: int) -> list[int]:
    """Seeds drawn anew at every run (inside a test: xdist workers must collect the same tests)."""
    return [int(s) for s in np.random.default_rng().integers(0, 10**6, n)]


def _solve(name: str, gamma: float | None = None) -> tuple[GridWorld, optimum.Optimum]:
    scene = load_scene(name)
    env = GridWorld(scene)
    return env, optimum.for_env(env, gamma if gamma is not None else scene.agent.get("gamma", 0.99), env.max_steps or EVAL_CAP)


def test_the_cliff_by_hand():
    env, opt = _solve("cliff")
    assert opt.n_reachable == 37  # 48 cells less the 10 cliff cells (they send you back) and the goal
    assert opt.start_value == opt.best_return == -13.0  # one up, eleven along the edge, one down
    assert opt.converged
    up, right = env.action_names.index("up"), env.action_names.index("right")
    assert opt.optimal[env.start_state].tolist() == [a == up for a in range(4)]
    assert opt.optimal[env.start_state - env.ncols, right]  # then along the edge


@pytest.mark.parametrize("name", GRID_SCENES)
def test_the_best_return_is_the_finite_horizon_optimum_of_exact(name):
    env, opt = _solve(name)
    dense = exact.optimum(exact.dense(env.P), env.max_steps or EVAL_CAP)
    assert opt.best_return == pytest.approx(dense.values[env.start_state], abs=1e-9)


@pytest.mark.parametrize("name", GRID_SCENES)
def test_value_iteration_converges_to_v_star(name):
    scene = load_scene(name)
    session = Session(scene, algo="value-iteration", params={"gamma": scene.agent.get("gamma", 0.99)})
    while not session.agent.converged:
        session.agent.sweep()
    opt = session.optimum()
    report = optimum.compare_agent(opt, session.agent)
    assert report.optimal_states == report.reachable_states == opt.n_reachable
    assert report.max_error < 1e-6


def test_gymnasium_frozenlake_matches_the_grid_scene():
    ours = _solve("frozenlake", gamma=0.99)[1]
    theirs = optimum.for_env(gym.make("FrozenLake-v1"), 0.99, 100)
    assert theirs.n_reachable == ours.n_reachable == 11  # 16 cells less 4 holes and the goal
    assert theirs.best_return == pytest.approx(ours.best_return) == pytest.approx(0.744, abs=5e-4)
    assert np.allclose(theirs.values, ours.values)


def test_cached_per_world_and_gamma():
    session = Session(load_scene("maze"))
    assert session.optimum() is session.optimum()
    session.agent.set("gamma", 0.9)
    assert session.optimum().gamma == 0.9


def test_a_walled_in_cell_is_not_reachable():
    # γ = 1 and -1 a step: a floor cell nobody can reach has no finite value; the rest still converges.
    rows = open_maze_map(30, walls=0.3, seed=4)
    scene = open_maze_scene(30, walls=0.3, seed=4)
    opt = optimum.for_env(make_env(scene), 1.0, EVAL_CAP)
    floor = np.array([ch != "#" for row in rows for ch in row])
    assert opt.converged and opt.n_reachable < floor.sum()
    assert np.isfinite(opt.values[opt.reachable]).all()


def _greedy_path(session: Session) -> list[int]:
    """The states the greedy policy walks through from the start (the cliff is deterministic)."""
    env, q = session.env, np.array(session.agent.q)
    s, path = env.start_state, []
    while s not in path and len(path) < 100:
        path.append(s)
        (_, s, _, done), = env.P[s][int(np.argmax(q[s]))]
        if done:
            break
    return path


def _ties_all_optimal(session: Session, opt: optimum.Optimum, s: int) -> bool:
    """Every action tied for the best Q(s, ·) is optimal: true whichever way ties are broken."""
    q = np.array(session.agent.q[s])
    return bool(opt.optimal[s][q >= q.max() - 1e-12].all())


def test_cliff_q_learning_is_optimal_on_its_path_and_sarsa_is_not():
    # Sutton & Barto, Example 6.6: after 500 episodes Q-learning's greedy policy walks the edge,
    # π*, while SARSA's (on-policy, ε = 0.1) keeps away from it. Ties are broken at random, so
    # "optimal" means every action tied for the best is optimal.
    for seed, (algo, on_the_optimum) in ((seed, case) for seed in fresh_seeds(5)
                                         for case in (("q-learning", True), ("sarsa", False))):
        session = Session(load_scene("cliff"), algo=algo, seed=seed)
        session.run(episodes=500)
        opt = session.optimum()
        path = _greedy_path(session)
        optimal_on_path = [_ties_all_optimal(session, opt, s) for s in path]
        assert all(optimal_on_path) is on_the_optimum, (algo, seed, optimal_on_path)
        if on_the_optimum:
            assert len(path) == 13


def test_train_json_reports_the_optimum():
    summary = run_training(RunSpec.from_scene("cliff", algo="q-learning", episodes=300, seed=fresh_seeds(1)[0]))
    assert summary["optimal_start_value"] == -13.0
    assert summary["reachable_states"] == 37
    assert 0 < summary["policy_optimal_states"] <= 37
    gym_run = run_training(RunSpec.from_scene("cartpole-tabular", episodes=2, seed=0, eval_episodes=1))
    assert "optimal_start_value" not in gym_run  # no model, nothing to compare with
