"""A long gradient round is shown as it goes (Snapshot.learning), and never changes what is learned."""

from __future__ import annotations

import numpy as np

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene

# Rounds of 16 gradient steps every 32 env steps, on a small network: quick, and long enough to see.
PARAMS = {"hidden_units": 16, "learning_starts": 64, "train_freq": 32, "gradient_steps": 16, "exploration_steps": 200}


def trained(publish_hz: float, seen: list | None = None) -> Session:
    session = Session(load_scene("cartpole"), algo="dqn", params=PARAMS, seed=5)

    def stop() -> bool:  # the trainer's check: what a UI would be sent at that moment
        if seen is not None:
            seen.append(session.snapshot.learning)
        return False

    session.run(stop, steps=600, publish_hz=publish_hz)
    return session


def test_a_round_publishes_its_progress_and_learns_exactly_what_it_learns_unwatched():
    seen: list = []
    watched = trained(1e9, seen)  # a publish period of a nanosecond: every gradient step is shown
    alone = trained(0)  # headless: no progress at all
    rounds = [s for s in seen if s is not None]
    assert rounds and {total for _, total in rounds} == {16}
    assert {done for done, _ in rounds} == set(range(1, 16))  # every step but the last: the round's end is a new snapshot
    assert watched.snapshot.learning is None and watched.agent.progress is None  # over with the run
    assert watched.total_steps == alone.total_steps == 600
    assert list(watched.stats.recent) == list(alone.stats.recent) and watched.stats.episodes == alone.stats.episodes
    nets = [s.agent.state_dict()["torch"]["networks"] for s in (watched, alone)]
    assert nets[0].keys() == nets[1].keys()
    for name in nets[0]:
        for key, tensor in nets[0][name].items():
            assert np.array_equal(tensor.numpy(), nets[1][name][key].numpy()), (name, key)
    assert alone.agent.progress is None
