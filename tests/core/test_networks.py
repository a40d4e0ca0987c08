"""The deep agents' networks: activation and init settings, and the numpy forward that acts."""

from __future__ import annotations

import numpy as np
import pytest

from rlplay.core.errors import HyperparameterError
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene


@pytest.mark.parametrize("activation", ["relu", "tanh"])
@pytest.mark.parametrize("init", ["torch", "orthogonal"])
def test_the_fast_forward_is_sequential_s_own_for_each_shape(activation, init):
    import torch

    from rlplay.core.agents import _torch

    with _torch.seeded(5):
        net = _torch.mlp(6, 32, 3, 3, activation=activation, init=init)
        x = torch.randn(17, 6)
    assert torch.equal(net(x), torch.nn.Sequential.forward(net, x))
    kind = {"relu": torch.nn.ReLU, "tanh": torch.nn.Tanh}[activation]
    assert [type(m) for m in net][1::2] == [kind] * 3
    # The same keys whatever the shape: a saved network loads into any of them.
    assert list(net.state_dict()) == ["0.weight", "0.bias", "2.weight", "2.bias", "4.weight", "4.bias", "6.weight", "6.bias"]


def test_orthogonal_init_is_sb3_s():
    import torch

    from rlplay.core.agents import _torch

    with _torch.seeded(1):
        policy = _torch.mlp(4, 64, 2, 2, out_scale=0.01, init="orthogonal")
        default = _torch.mlp(4, 64, 2, 2, out_scale=0.01)
    hidden = policy[2].weight.detach()  # 64 x 64: W Wᵀ = gain² I, gain √2
    assert torch.allclose(hidden @ hidden.T, 2.0 * torch.eye(64), atol=1e-4)
    head = policy[4].weight.detach()  # 2 x 64: orthonormal rows times 0.01
    assert torch.allclose(head @ head.T, 1e-4 * torch.eye(2), atol=1e-8)
    assert all(float(m.bias.detach().abs().max()) == 0.0 for m in policy if isinstance(m, torch.nn.Linear))
    d = default[2].weight.detach()
    assert not torch.allclose(d @ d.T, 2.0 * torch.eye(64), atol=0.1)  # torch's default is not orthogonal
    assert float(default[0].bias.detach().abs().max()) > 0.0


@pytest.mark.parametrize("activation", ["relu", "tanh"])
def test_the_numpy_forward_agrees_with_torch_and_follows_the_weights(activation):
    import torch

    from rlplay.core.agents import _torch

    with _torch.seeded(2):
        net = _torch.mlp(4, 64, 2, 2, activation=activation, init="orthogonal")
        x = torch.randn(50, 4)
    fast = net.numpy_forward()
    for _ in range(3):
        with torch.no_grad():
            want = net(x).numpy()
        assert np.allclose(fast(x.numpy()), want, rtol=1e-5, atol=1e-6)  # rows
        assert np.allclose(fast(x.numpy()[7]), want[7], rtol=1e-5, atol=1e-6)  # one row
        # An optimiser changes the weights in place: the numpy views see the new ones.
        opt = _torch.adam(list(net.parameters()), 0.1)
        _torch.descend(opt, (net(x) ** 2).mean() * 10, list(net.parameters()), 0.0)
    assert not np.allclose(fast(x.numpy()), want, atol=1e-3)  # (so the loop above did change the net)


@pytest.mark.parametrize("algo", ["ppo", "reinforce", "dqn"])
def test_the_settings_shape_every_deep_agent(algo):
    import torch

    session = Session(load_scene("cartpole"), algo=algo, params={"activation": "tanh", "init": "orthogonal"}, seed=3)
    nets = list(session.agent.networks.values())
    assert nets and all(any(isinstance(m, torch.nn.Tanh) for m in net) for net in nets)
    first = nets[0][0].weight.detach()  # 64 x 4: orthonormal columns times √2
    assert torch.allclose(first.T @ first, 2.0 * torch.eye(4), atol=1e-4)
    plain = Session(load_scene("cartpole"), algo=algo, seed=3)
    assert all(isinstance(m, torch.nn.ReLU) for m in list(plain.agent.networks.values())[0][1::2][:-1])


def test_a_bad_activation_names_the_choices():
    with pytest.raises(HyperparameterError, match=r"activation.*relu.*tanh"):
        Session(load_scene("cartpole-ppo"), params={"activation": "sigmoid"}, seed=0)


def test_a_tanh_agent_saved_acts_the_same_loaded(tmp_path):
    session = Session(load_scene("cartpole-ppo"), params={"n_steps": 64}, seed=4)
    session.run(steps=300)
    path = tmp_path / "a.rlplay"
    session.save(str(path))
    loaded = Session.load(str(path))
    assert loaded.agent.config.activation == "tanh" and loaded.agent.config.init == "orthogonal"
    obs = [np.array([0.01 * i, -0.2, 0.03 * i, 0.1], dtype=np.float32) for i in range(-5, 6)]
    assert loaded.agent.greedy_batch(obs) == session.agent.greedy_batch(obs)
    assert [loaded.agent.greedy(o) for o in obs] == [session.agent.greedy(o) for o in obs]
    assert np.array_equal(loaded.agent.probs(obs[0]), session.agent.probs(obs[0]))


def test_a_policy_network_put_in_place_is_the_one_that_acts():
    """A subclass may build its own policy network after PolicyAgent's: acting follows it."""
    import torch

    from rlplay.core.agents import _torch

    session = Session(load_scene("cartpole-ppo"), seed=6)
    agent = session.agent
    obs = [np.array([0.02 * i, 0.3, -0.04 * i, -0.2], dtype=np.float32) for i in range(-6, 7)]
    with _torch.seeded(9):
        other = _torch.mlp(4, 16, 1, 2, init="orthogonal", out_scale=1.0)  # strongly opinionated, unlike the start
    with torch.no_grad():
        want = other(torch.from_numpy(np.stack(obs))).argmax(dim=1).tolist()
    agent.networks["policy"] = other
    assert agent.greedy_batch(obs) == want
    assert [agent.greedy(o) for o in obs] == want

    class Plain(torch.nn.Module):  # no numpy forward: acting goes through torch
        def forward(self, x):
            return other(x)

    agent.networks["policy"] = Plain()
    assert agent.greedy_batch(obs) == want and [agent.greedy(o) for o in obs] == want
