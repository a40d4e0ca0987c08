"""Prediction agents (TD(0), n-step TD, constant-α MC, batch), n-step SARSA, and the Gambler's
problem: the updates against hand arithmetic, the exact values against the model."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from rlplay.core import agents
from rlplay.core.agents import Transition, World
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene


def _walk_agent(algo: str, **params):
    env = gym.make("rlplay/RandomWalk-v0", n=5).unwrapped
    world = World(env.observation_space, env.action_space, ("left", "right"), model=env.P)
    return agents.agent_class(algo)(world, agents.make_config(algo, params), seed=0)


def _t(s, s2, r=0.0, done=False) -> Transition:
    return Transition(s, 1 if s2 > s else 0, r, s2, done, False)


def test_exact_values_of_the_random_walk_come_from_the_model():
    agent = _walk_agent("td-prediction")
    assert agent.exact[1:-1] == pytest.approx([1 / 6, 2 / 6, 3 / 6, 4 / 6, 5 / 6])
    walk19 = gym.make("rlplay/RandomWalk-v0", n=19, left_reward=-1.0).unwrapped
    world = World(walk19.observation_space, walk19.action_space, ("left", "right"), model=walk19.P)
    exact = agents.agent_class("td-prediction")(world, agents.make_config("td-prediction", {}), seed=0).exact
    assert exact[1:-1] == pytest.approx(np.arange(-9, 10) / 10)


def test_td0_updates_each_step_and_mc_at_the_end():
    td = _walk_agent("td-prediction", alpha=0.5, v_init=0.5)
    td.learn(_t(3, 4))
    assert td.v[3] == pytest.approx(0.5)  # 0.5 + 0.5 (0 + 0.5 − 0.5)
    td.learn(_t(4, 5))
    td.learn(_t(5, 6, 1.0, True))
    assert td.v[5] == pytest.approx(0.75) and td.v[4] == pytest.approx(0.5)
    mc = _walk_agent("mc-prediction", alpha=0.5, v_init=0.5)
    for t in (_t(3, 4), _t(4, 5)):
        mc.learn(t)
    assert mc.v[3] == 0.5 and mc.v[4] == 0.5  # nothing before the return is known
    mc.learn(_t(5, 6, 1.0, True))
    assert [mc.v[s] for s in (3, 4, 5)] == pytest.approx([0.75, 0.75, 0.75])


def test_n_step_td_waits_n_steps():
    agent = _walk_agent("td-prediction", alpha=1.0, n=2, v_init=0.5)
    agent.learn(_t(3, 4))
    assert agent.v[3] == 0.5
    agent.learn(_t(4, 5))  # G = 0 + 0 + V(5) = 0.5 for S_0 = 3
    assert agent.v[3] == 0.5
    agent.learn(_t(5, 6, 1.0, True))  # then V(4) ← 0 + 1, V(5) ← 1
    assert agent.v[4] == 1.0 and agent.v[5] == 1.0


def test_batch_td_converges_to_the_certainty_equivalence_estimate():
    agent = _walk_agent("td-prediction", alpha=0.05, batch=True)
    agent.learn(_t(3, 4))
    agent.learn(_t(4, 5))
    agent.learn(_t(5, 6, 1.0, True))
    assert [agent.v[s] for s in (3, 4, 5)] == pytest.approx([1.0, 1.0, 1.0], abs=0.02)


def test_n_step_sarsa_with_n_1_is_sarsa():
    scene = load_scene("cliff")
    one = Session(scene, algo="n-step-sarsa", params={"n": 1}, seed=3)
    sarsa = Session(scene, algo="sarsa", seed=3)
    one.run(episodes=30, publish_hz=0)
    sarsa.run(episodes=30, publish_hz=0)
    assert np.allclose(one.agent.q, sarsa.agent.q)


def test_n_step_sarsa_reaches_the_goal_on_a_grid():
    session = Session(load_scene("gridworld"), algo="n-step-sarsa", params={"n": 4}, seed=1)
    session.run(episodes=200, publish_hz=0)
    assert session.evaluate(5) == [session.optimum().best_return] * 5


def test_gambler_value_iteration_gives_the_chance_of_winning():
    session = Session(load_scene("gambler"), seed=0)
    while not session.agent.converged:
        session.step()
    v = session.agent.view(None).values
    assert v[50] == pytest.approx(0.4) and v[25] == pytest.approx(0.16) and v[75] == pytest.approx(0.64)
    policy = session.agent.view(None).policy
    assert np.flatnonzero(policy[50] > 0).tolist() == [49]  # stake 50, alone
    assert {min(a + 1, 40) for a in np.flatnonzero(policy[40] > 0)} == {10, 40}  # two tied stakes (stakes over 40 are 40)
