"""The tutorial's bugs as DQN settings: off by default, each does what its name says, and the
step inspector's bug note says what it changed in the step's target."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest

from rlplay.core.agents.base import Transition, World
from rlplay.core.agents.dqn import DQN, DQNConfig
from rlplay.core.params import active_bugs, build_config, recorded, specs
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

BUGS = ("bug_truncation_ends", "bug_target_every_100_episodes", "bug_epsilon_per_gradient_step",
        "bug_no_target_network", "bug_replay_of_one")
WORLD = World(gym.spaces.Box(-1.0, 1.0, (4,), np.float32), gym.spaces.Discrete(2), ("left", "right"))
SMALL = {"hidden_units": 16, "learning_starts": 4, "train_freq": 1, "batch_size": 4, "buffer_size": 100, "target_update": 10}


def agent(**settings) -> DQN:
    return DQN(WORLD, build_config(DQNConfig, {**SMALL, **settings}), seed=3)


def transition(rng: np.random.Generator, *, truncated: bool = False) -> Transition:
    obs, nxt = rng.uniform(-1, 1, 4).astype(np.float32), rng.uniform(-1, 1, 4).astype(np.float32)
    return Transition(obs, int(rng.integers(2)), 1.0, nxt, False, truncated)


def test_every_bug_is_a_setting_off_by_default_and_left_out_of_the_record_while_off():
    known = specs(DQNConfig)
    assert all(known[name].bug and known[name].type is bool and DQNConfig().__getattribute__(name) is False for name in BUGS)
    assert [n for n, s in known.items() if s.bug] == list(BUGS)
    off = recorded(DQNConfig())
    assert not set(BUGS) & set(off) and "lr" in off
    on = build_config(DQNConfig, {"bug_replay_of_one": True})
    assert recorded(on)["bug_replay_of_one"] is True and active_bugs(on) == ["bug_replay_of_one"]


def test_truncation_bug_stores_a_time_limit_cut_as_an_end_and_says_so():
    rng = np.random.default_rng(0)
    fixed, buggy = agent(), agent(bug_truncation_ends=True)
    t = transition(rng, truncated=True)
    u_fixed, u_buggy = fixed.learn(t), buggy.learn(t)
    assert fixed.memory.terminated[0] == 0.0 and buggy.memory.terminated[0] == 1.0
    assert u_fixed.bug_note == ""
    value = buggy._next_value(t.next_obs)
    assert u_buggy.bug_note == f"truncated: bootstraps from V(s′) = {value:.4g} — with the bug, 0"


def test_truncation_bug_drops_the_bootstrap_from_the_inspectors_target():
    rng = np.random.default_rng(1)
    fixed, buggy = agent(), agent(bug_truncation_ends=True)
    for _ in range(6):
        t = transition(rng)
        fixed.learn(t), buggy.learn(t)
    t = transition(rng, truncated=True)
    u_fixed, u_buggy = fixed.learn(t), buggy.learn(t)
    assert u_buggy.kind == "batch" and u_buggy.td_target == pytest.approx(1.0)
    assert u_fixed.td_target == pytest.approx(1.0 + 0.99 * fixed._next_value(t.next_obs))
    assert "with the bug, 0" in u_buggy.bug_note


def test_target_every_100_episodes_ignores_target_update_steps():
    rng = np.random.default_rng(2)
    fixed, buggy = agent(), agent(bug_target_every_100_episodes=True)
    for _ in range(25):
        t = transition(rng)
        fixed.learn(t), buggy.learn(t)
    assert fixed.synced_at == 20 and buggy.synced_at == 0
    assert "target 26 steps old — without the bug ≤ 9" == buggy.learn(transition(rng)).bug_note
    for _ in range(99):
        buggy.end_episode()
    assert buggy.synced_at == 0
    buggy.end_episode()
    assert buggy.synced_at == buggy.steps
    q = [p.detach().clone() for p in buggy.q_net.parameters()]
    assert all(bool((a == b).all()) for a, b in zip(q, buggy.target_net.parameters()))


def test_epsilon_per_gradient_step_decays_at_every_gradient_step_not_episode():
    rng = np.random.default_rng(3)
    settings = dict(exploration_steps=0, epsilon_decay=0.9, epsilon_min=0.01, gradient_steps=2)
    fixed, buggy = agent(**settings), agent(**settings, bug_epsilon_per_gradient_step=True)
    for _ in range(10):  # 4 steps of collection, then 6 rounds of 2 gradient steps
        t = transition(rng)
        fixed.learn(t), buggy.learn(t)
    assert fixed.epsilon == 1.0 and buggy.epsilon == pytest.approx(0.9 ** 12)
    fixed.end_episode(), buggy.end_episode()
    assert fixed.epsilon == pytest.approx(0.9) and buggy.epsilon == pytest.approx(0.9 ** 12)
    assert "— without the bug 0.9" in buggy.learn(transition(rng)).bug_note


def test_no_target_network_bootstraps_from_the_q_network():
    import torch

    rng = np.random.default_rng(4)
    a, b = agent(bug_no_target_network=True), agent(bug_no_target_network=True)
    with torch.no_grad():  # a different target network must change nothing
        for p in b.target_net.parameters():
            p.add_(1.0)
    for _ in range(8):
        t = transition(rng)
        a.learn(t), b.learn(t)
    assert all(bool((p == q).all()) for p, q in zip(a.q_net.parameters(), b.q_net.parameters()))
    note = a.learn(transition(rng)).bug_note
    assert "from the Q-network itself — without the bug" in note


def test_replay_of_one_learns_from_the_latest_transition_alone():
    rng = np.random.default_rng(5)
    buggy = agent(bug_replay_of_one=True)
    for _ in range(8):
        update = buggy.learn(transition(rng))
    assert buggy.memory.last_ages().tolist() == [0]
    assert "on the latest transition alone" in update.note
    assert buggy.trace.td_errors[-1].shape == (1,)


def test_the_three_tutorial_bugs_together_run_in_a_session_and_are_named_in_its_internals():
    bugs = {"bug_truncation_ends": True, "bug_target_every_100_episodes": True, "bug_epsilon_per_gradient_step": True}
    session = Session(load_scene("cartpole-tutorial"), params=bugs, seed=0)
    session.run(steps=300)
    assert session.snapshot.view.internals.bugs == tuple(bugs)
    assert all(session.hyperparameters()[name] is True for name in bugs)
    assert session.agent.epsilon < 0.995 ** 200  # decayed at each of its ~270 gradient steps
    pickle.loads(pickle.dumps(session.snapshot.view.internals))  # a worker process can send it
