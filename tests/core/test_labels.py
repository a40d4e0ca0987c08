"""The words for an env's numbers: they live in the core, for any front end."""

from __future__ import annotations

import numpy as np

from rlplay.core.envs.labels import observation_labels, state_labeller, tuple_text
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import load_scene


class _Codec:
    def parts(self, index: int) -> tuple[int, ...]:
        return (14, 1, index)


def test_blackjack_states_read_as_cards_and_other_tuples_as_their_parts():
    assert tuple_text("Blackjack-v1", _Codec())(1) == "player 14 · dealer A · usable ace"
    assert tuple_text("Blackjack-v1", _Codec(), short=True)(0) == "14 v A"
    assert tuple_text("Other-v0", _Codec())(0) == "obs[0] 14 · obs[1] 1 · obs[2] 0"


def test_observation_labels_by_env_id_and_none_for_an_unknown_env():
    assert observation_labels("MountainCar-v0") == ("position", "velocity")
    assert observation_labels("Nothing-v0") == ()


def test_grid_states_are_named_by_row_and_column():
    session = Session(load_scene("gridworld"), seed=0)
    label = state_labeller(session)
    ncols = session.env.ncols
    assert label(ncols + 2) == "1,2"
    assert label(np.int64(0)) == "0,0"
