"""A Tuple of Discrete observations (Blackjack's (player sum, dealer card, usable ace)) as one
index, so tabular agents see one state number; :class:`TupleIndex` turns it back into its parts."""

from __future__ import annotations

from typing import Any

import gymnasium as gym


def is_discrete_tuple(space: gym.Space) -> bool:
    return isinstance(space, gym.spaces.Tuple) and all(isinstance(s, gym.spaces.Discrete) for s in space.spaces)


class TupleIndex:
    """Mixed-radix numbering of a Tuple(Discrete(n0), Discrete(n1), ...): the last part varies fastest."""

    def __init__(self, space: gym.spaces.Tuple) -> None:
        self.sizes = tuple(int(s.n) for s in space.spaces)
        self.starts = tuple(int(s.start) for s in space.spaces)
        self.strides = []
        stride = 1
        for n in reversed(self.sizes):
            self.strides.insert(0, stride)
            stride *= n
        self.n = stride

    def index(self, parts: Any) -> int:
        return sum((int(v) - start) * stride for v, start, stride in zip(parts, self.starts, self.strides))

    def parts(self, index: int) -> tuple[int, ...]:
        index = int(index)
        return tuple(index // stride % n + start for n, start, stride in zip(self.sizes, self.starts, self.strides))


class FlattenDiscreteTuple(gym.ObservationWrapper):
    """Observations become ``TupleIndex.index(obs)``: one Discrete space of every combination."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.codec = TupleIndex(env.observation_space)
        self.observation_space = gym.spaces.Discrete(self.codec.n)

    def observation(self, obs: Any) -> int:
        return self.codec.index(obs)
