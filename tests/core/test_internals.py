"""Deep agents' internals: what the snapshot carries, checked against numbers computed here."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from rlplay.core.agents.internals import Histogram, Internals, explained_variance
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene


def test_histogram_counts_every_finite_value_once():
    values = np.array([0.0, 0.5, 1.0, 1.0, np.nan, 3.0])
    h = Histogram.of("x", values, bins=3, tail=0.0)
    assert h.counts == (2, 2, 1) and h.n == 5 and (h.low, h.high) == (0.0, 3.0)


def test_histogram_puts_the_far_tails_in_its_end_bins():
    values = np.concatenate([np.linspace(-1.0, 1.0, 98), [-50.0, 80.0]])
    h = Histogram.of("x", values, bins=4)
    assert -1.0 <= h.low < -0.9 and 0.9 < h.high <= 1.0 and sum(h.counts) == 100
    # The outliers counted at the ends, not stretching the range: the 98 in the middle fill every bin evenly.
    assert min(h.counts) >= 24 and h.counts[0] >= 25 and h.counts[-1] >= 25


def test_explained_variance_is_one_for_a_perfect_critic_and_zero_for_a_constant():
    target = np.array([1.0, 2.0, 4.0])
    assert explained_variance(target, target) == 1.0
    assert explained_variance(np.full(3, target.mean()), target) == pytest.approx(0.0)
    assert explained_variance(target, np.ones(3)) is None


def test_dqn_internals_after_training_rounds():
    from rlplay.core.agents.dqn import RECORD_EVERY

    session = Session(load_scene("cartpole"), params={"learning_starts": 200, "train_freq": 100, "gradient_steps": 4}, seed=1)
    assert session.snapshot.view.internals.updates == 0 and session.snapshot.view.internals.q_values is None
    rounds = RECORD_EVERY // 4 + 1  # 4 gradient steps a round: the last round's first step is the second traced
    steps = 200 + 100 * rounds
    session.run(steps=steps)
    inside: Internals = session.snapshot.view.internals
    agent = session.agent
    assert inside.updates == 4 * rounds  # 4 gradient steps in each round, at steps 300, 400, ...
    assert len(inside.get("loss").values) == 2 and inside.get("epsilon").last == pytest.approx(agent.epsilon)
    assert inside.get("grad_norm").last > 0
    td = inside.histograms[0]
    assert td.name == "TD error" and td.n == 2 * 64 and sum(td.counts) == td.n
    assert inside.q_values.actions == ("0", "1") and inside.q_values.states == 128
    # Q over the replay agrees with the network on 128 of the stored states, evenly spread.
    q = np.stack([agent.forward("q", s) for s in agent.memory.obs[np.unique(np.linspace(0, steps - 1, 128).astype(int))]])
    assert inside.q_values.mean == pytest.approx(tuple(q.mean(axis=0)), rel=1e-4)
    facts = dict(inside.facts)
    assert facts["replay"] == f"{steps:,} / 100,000" and facts["target sync"] == f"in {256 - steps % 256} steps"
    ages = inside.get("age").last
    assert 0 <= ages <= steps


@pytest.mark.parametrize("scene", ["cartpole-ppo", "cartpole-a2c", "cartpole-reinforce"])
def test_policy_agents_report_entropy_kl_and_explained_variance(scene):
    session = Session(load_scene(scene), seed=2)
    session.run(steps=1200)
    inside = session.snapshot.view.internals
    assert inside.updates > 0 and inside.algo == session.algo
    for name in ("entropy", "approx_kl", "adv_std", "grad_norm", "explained_variance"):
        series = inside.get(name)
        assert series is not None and series.values, name
    assert 0 < inside.get("entropy").last <= np.log(2) + 1e-6
    assert inside.get("approx_kl").last >= 0
    assert dict(inside.facts)["lr"] == f"{session.agent.config.lr:.3g}"
    assert bool(inside.get("clip_fraction").values) == (scene == "cartpole-ppo")
    pickle.loads(pickle.dumps(inside))


def test_tabular_agents_have_no_internals():
    session = Session(load_scene("cliff"), seed=0)
    session.run(steps=50)
    assert session.snapshot.view.internals is None
