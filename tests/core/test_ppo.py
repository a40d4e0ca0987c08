"""PPO: the clipped objective and GAE by hand, learning on small budgets, saving, live settings, seeds."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from rlplay.core.agents.base import Transition
from rlplay.core.agents.ppo import clipped_surrogate
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

GRID_PPO = {"hidden_units": 32, "n_steps": 64, "n_epochs": 4, "minibatch_size": 32, "lr": 3e-3}


def test_clipped_surrogate_by_hand():
    ratio = torch.tensor([0.5, 1.0, 1.5, 1.5, 0.5], requires_grad=True)
    adv = torch.tensor([1.0, -1.0, 1.0, -1.0, -1.0])
    loss = clipped_surrogate(ratio, adv, 0.2)
    # min(ρA, clip(ρ, 0.8, 1.2)A) per sample: min(0.5, 0.8), min(−1, −1), min(1.5, 1.2), min(−1.5, −1.2), min(−0.5, −0.8)
    assert loss.item() == pytest.approx(-(0.5 - 1.0 + 1.2 - 1.5 - 0.8) / 5)
    loss.backward()
    # The gradient −A/n flows only where the unclipped term is the smaller: samples 0, 1 and 3.
    assert ratio.grad.tolist() == pytest.approx([-0.2, 0.2, 0.0, 0.2, 0.0])


def test_one_update_by_hand():
    """A three-step rollout with a critic that says 0.5 everywhere: GAE, the losses and the KL by hand."""
    params = {"n_steps": 3, "n_epochs": 1, "minibatch_size": 3, "gamma": 0.9, "gae_lambda": 0.5,
              "normalize_advantage": False, "value_coef": 0.5, "entropy_coef": 0.0, "hidden_units": 8}
    session = Session(load_scene("cartpole"), algo="ppo", params=params, seed=0)
    agent = session.agent
    head = agent.networks["critic"][-1]
    with torch.no_grad():
        head.weight.zero_()
        head.bias.fill_(0.5)
    obs = [np.array([0.01 * i, 0.0, 0.02, 0.0], dtype=np.float32) for i in range(4)]
    rollout = [Transition(obs[0], 0, 1.0, obs[1], False, False), Transition(obs[1], 1, 1.0, obs[2], False, False),
               Transition(obs[2], 0, 1.0, obs[3], True, False)]
    assert [agent.learn(t).kind for t in rollout] == ["stored", "stored", "batch"]
    # δ = r + γ(1 − terminated)V(s') − V(s): 0.95, 0.95, 0.5; A_t = δ_t + γλ A_{t+1} (0.45 = γλ)
    a2 = 0.5
    a1 = 0.95 + 0.45 * a2
    a0 = 0.95 + 0.45 * a1
    adv = np.array([a0, a1, a2])
    stats = agent.last_stats
    # One epoch of one minibatch: the only gradient step is taken at π = π_old, so ρ = 1 throughout.
    assert stats["policy_loss"] == pytest.approx(-adv.mean(), rel=1e-5)
    # R = A + V_old(s) and V(s) = 0.5 still: the critic's error is A itself.
    assert stats["value_loss"] == pytest.approx((adv ** 2).mean(), rel=1e-5)
    assert stats["loss"] == pytest.approx(-adv.mean() + 0.5 * (adv ** 2).mean(), rel=1e-5)
    assert stats["clip_fraction"] == 0.0
    assert stats["approx_kl"] > 0.0  # the step moved the policy
    assert (agent.minibatches, agent.minibatch_rows) == (1, 3)
    assert agent.rollout == []


def test_epochs_and_minibatches_per_rollout_and_the_inspector_note():
    session = Session(load_scene("cartpole-ppo"), params={"n_steps": 40, "n_epochs": 3, "minibatch_size": 16}, seed=0)
    updates = [session.step().update for _ in range(40)]
    assert [u.kind for u in updates] == ["stored"] * 39 + ["batch"]
    assert updates[0].note == "1 of 40 rollout steps gathered"
    stats = session.agent.last_stats
    note = updates[-1].note
    assert note.startswith("update 1: 3 epochs × 3 minibatches of 16\n")  # 16 + 16 + 8 = 40
    for words in ("policy loss", "value loss", "entropy", "KL ≈", "clipped"):
        assert words in note
    assert all(len(line) <= 40 for line in note.splitlines())  # fits the inspector
    assert updates[-1].loss == pytest.approx(stats["loss"])
    assert 0.0 <= stats["clip_fraction"] <= 1.0 and stats["approx_kl"] >= 0.0


@pytest.mark.slow  # 10,000 steps of PPO
def test_learns_cartpole_on_a_small_budget():
    session = Session(load_scene("cartpole-ppo"), seed=0)
    before = float(np.mean(session.evaluate(10)))
    session.run(steps=10_000)
    after = float(np.mean(session.evaluate(10)))
    assert after >= 3 * before and after >= 150, (before, after)


@pytest.mark.slow  # 4000 steps of PPO
def test_learns_the_gridworld_optimum_one_hot():
    session = Session(load_scene("gridworld"), algo="ppo", params=GRID_PPO, seed=0)
    assert session.agent.codec.discrete and session.agent.codec.dim == session.world.n_states  # one-hot states
    assert session.evaluate(1)[0] == -100.0  # the untrained policy wanders to the step limit
    session.run(steps=4000)
    assert session.evaluate(1)[0] == -8.0  # the shortest path (value iteration's optimum)
    view = session.agent.view(session.obs)
    assert view.values.shape == view.greedy.shape == (session.world.n_states,)


def short_run(seed: int, steps: int = 600) -> list[str]:
    session = Session(load_scene("gridworld"), algo="ppo", params={**GRID_PPO, "hidden_units": 16}, seed=seed)
    records: list[str] = []
    session.run(steps=steps, on_episode=lambda r: records.append(json.dumps(r.to_json())))
    return records


def test_same_seed_same_metrics():
    first, second = short_run(3), short_run(3)
    assert first and first == second
    assert any('"loss"' in line for line in first)  # updates happened
    assert short_run(4) != first


def test_save_load_evaluate_round_trip(tmp_path):
    session = Session(load_scene("cartpole-ppo"), params={"hidden_units": 32, "n_steps": 128}, seed=1)
    session.run(steps=1000)
    path = tmp_path / "agent.rlplay"
    session.save(str(path))
    loaded = Session.load(str(path))
    assert loaded.algo == "ppo" and loaded.agent.updates == session.agent.updates == 7
    assert loaded.evaluate(5, seed=7) == session.evaluate(5, seed=7)
    for name, net in session.agent.networks.items():
        for a, b in zip(net.state_dict().values(), loaded.agent.networks[name].state_dict().values()):
            assert (a == b).all()
    # Putting a state back (keep-best does) drops the rollout the replaced policy gathered.
    assert len(session.agent.rollout) == 1000 - 7 * 128
    session.agent.load_state_dict(session.agent.state_dict())
    assert session.agent.rollout == []


def test_live_settings_reach_the_agent():
    session = Session(load_scene("cartpole-ppo"), params={"hidden_units": 16, "n_steps": 64, "n_epochs": 4}, seed=0)
    session.run(steps=64)
    opt = session.agent.optimiser
    # lr up from the preset's 1e-3: steps large enough that the tiny clip range bites (at 1.5e-4 some
    # ratios moved less than 1e-4, and the share clipped depended on the preset's λ).
    changes = {"lr": 2e-3, "clip_range": 1e-4, "entropy_coef": 0.05, "gamma": 0.9, "gae_lambda": 0.5}
    for name, value in changes.items():
        session.set_hyperparameter(name, value)
    session.run(steps=64)
    cfg = session.agent.config
    assert {name: getattr(cfg, name) for name in changes} == changes
    assert all(g["lr"] == 2e-3 for g in opt.param_groups) and session.agent.optimiser is opt
    # A clip range this small clips nearly every ratio after the first gradient step of four.
    assert session.agent.last_stats["clip_fraction"] > 0.5


def test_nan_reward_stops_training_naming_the_step():
    import math

    import gymnasium as gym

    from rlplay.core.errors import DivergenceError

    session = Session(load_scene("cartpole-ppo"), params={"hidden_units": 16, "n_steps": 16}, seed=0)
    session.run(steps=30)
    session.env = gym.wrappers.TransformReward(session.env, lambda r: math.nan)
    with pytest.raises(DivergenceError, match=r"ppo diverged at step 32: the loss is nan"):
        session.run(steps=100)
