"""What the tile-coded control agents share: q̂(s, a, w) = Σ w over the active tiles of (s, a).

Tile coding (Sutton's tiles3, :mod:`rlplay.core.approx.tiles`) over the observation's box: the
scene's ``[env.discretise] low/high`` where given, else the observation space's bounds. Weights
start at 0 (optimistic where every reward is −1: Mountain Car explores with ε = 0). ``alpha`` is
the book's α × tilings: 0.5 means α = 0.5/8 per weight with 8 tilings, so one update moves q̂(s, a)
half-way to its target.

Only training adds tiles to the table; ``greedy`` and ``view`` read it (an unseen tile is worth its
initial weight), so evaluating and drawing never change what is learned.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import gymnasium as gym
import numpy as np

from rlplay.core.agents.base import Agent, AgentView, Update, World
from rlplay.core.approx.tiles import IHT, TileCoder, tile_coords
from rlplay.core.params import hp

SURFACE = (40, 20)  # cost-to-go cells drawn: positions × velocities (fixed: a frame's cost never grows)


@dataclass(frozen=True)
class TileConfig:
    """Settings of the tile-coded linear control agents."""

    alpha: float = hp(0.5, "Step size α × tilings: how far one update moves q̂(s, a) toward its target (the book's 0.5/8 is 0.5).", low=0.0, low_open=True, high=2.0)
    gamma: float = hp(1.0, "Discount factor γ for future rewards.", low=0.0, high=1.0)
    epsilon: float = hp(0.0, "Exploration rate ε: chance of a random action (0: q̂ = 0 is optimistic enough).", low=0.0, high=1.0)
    epsilon_min: float = hp(0.0, "Floor for ε when it decays.", low=0.0, high=1.0)
    epsilon_decay: float = hp(1.0, "ε is multiplied by this after every episode (1 = no decay).", low=0.0, low_open=True, high=1.0)
    tilings: int = hp(8, "Number of tilings, each offset asymmetrically (a power of 2, at least 4 × the dimensions).", low=1, high=64, live=False)
    tiles: int = hp(8, "Tiles across each dimension's range, per tiling.", low=1, high=64, live=False)
    q_init: float = hp(0.0, "Initial q̂(s, a) everywhere, spread over the tilings (optimistic where rewards are positive).", live=False)
    iht_size: int = hp(4096, "Size of the index hash table: most distinct tiles (then they share weights).", low=16, high=1_000_000, live=False)


def observation_box(world: World) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The box to tile: the scene's bounds, else the observation space's (which must be finite)."""
    if world.bounds is not None:
        return world.bounds
    space = world.observation_space
    if not isinstance(space, gym.spaces.Box) or not (np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))):
        raise ValueError("tile coding needs bounded observations; give [env.discretise] low and high")
    return tuple(map(float, space.low)), tuple(map(float, space.high))


class TileCodedAgent(Agent):
    """ε-greedy over a tile-coded linear q̂; subclasses say what the targets are."""

    tabular = False
    needs_box = True
    Config = TileConfig

    def __init__(self, world: World, config: Any, seed: int) -> None:
        super().__init__(world, config, seed)
        self.low, self.high = observation_box(world)
        self.coder = TileCoder(self.low, self.high, config.tilings, config.tiles, config.iht_size)
        self.w0 = config.q_init / config.tilings  # every weight's start, so q̂ = q_init where nothing is learned
        self.w = [self.w0] * config.iht_size  # a list: summing 8 of its items beats numpy's fancy indexing
        self.actions = list(range(world.n_actions))
        self._cached: tuple[Any, list[list[int]]] | None = None  # (obs, its features)
        self._surface_coords: list[tuple] | None = None
        self._surface_index: np.ndarray | None = None

    # --- q̂ -----------------------------------------------------------------------------------
    def features(self, obs: Any) -> list[list[int]]:
        """Active tiles of (obs, a) for every action, adding unseen tiles (training only)."""
        cached = self._cached
        if cached is None or cached[0] is not obs:  # the session hands the same object to act and learn
            cached = self._cached = (obs, self.coder.active(obs, self.actions))
        return cached[1]

    def q_values(self, tiles: list[list[int]]) -> list[float]:
        get = self.w.__getitem__
        return [sum(map(get, active)) for active in tiles]

    def q_read(self, obs: Any) -> list[float]:
        """q̂(obs, ·) without adding tiles: an unseen tile is worth its initial weight."""
        w, w0 = self.w, self.w0
        return [sum(w0 if i is None else w[i] for i in active) for active in self.coder.active(obs, self.actions, readonly=True)]

    def best(self, q: list[float]) -> int:
        top = max(q)
        tied = [a for a, v in enumerate(q) if v == top]
        return tied[0] if len(tied) == 1 else tied[int(self.rng.integers(len(tied)))]

    def epsilon_greedy(self, obs: Any) -> int:
        if self.config.epsilon > 0 and self.rng.random() < self.config.epsilon:
            return int(self.rng.integers(len(self.actions)))
        return self.best(self.q_values(self.features(obs)))

    def update(self, active: list[int], target: float, next_action: int | None = None) -> Update:
        """w ← w + α/tilings [target − q̂(s, a)] ∇q̂: every active tile's weight moves the same."""
        w = self.w
        before = sum(map(w.__getitem__, active))
        error = target - before
        step = self.config.alpha / self.config.tilings * error
        for i in active:
            w[i] += step
        return Update("td", target, error, before, before + step * len(active), next_action=next_action)

    # --- evaluation and display -----------------------------------------------------------------
    def greedy(self, obs: Any) -> int:
        q = self.q_read(obs)
        top, n = max(q), len(q)
        # Ties (every unseen state): searched from an action fixed by the state itself, with no draw
        # (evaluating must not change training); always the first would push left forever.
        start = hash(tuple(float(x) for x in obs)) % n
        return next((start + k) % n for k in range(n) if q[(start + k) % n] == top)

    def view(self, obs: Any, states: Sequence[int] | None = None) -> AgentView:
        current = {"q": tuple(self.q_read(obs))} if obs is not None else {}
        stats = {"tiles used": self.coder.iht.count(), "overfull": self.coder.iht.overfull}
        if len(self.low) != 2:
            return AgentView(current=current, stats=stats)
        return AgentView(current=current, stats=stats, surface=self.cost_to_go(), surface_bounds=(self.low, self.high))

    def cost_to_go(self) -> np.ndarray:
        """−max_a q̂ on a fixed SURFACE grid (rows: velocity, low to high; columns: position).

        Each cell's tile coordinates are made once; their table indices are looked up only until
        they exist (the table never renumbers a tile), so the cost per call is bounded and small.
        """
        nx, nv = SURFACE
        if self._surface_coords is None:
            xs, vs = np.linspace(self.low[0], self.high[0], nx), np.linspace(self.low[1], self.high[1], nv)
            cells = [tile_coords(self.config.tilings, self.coder.scaled((x, v))) for v in vs for x in xs]
            self._surface_coords = [tuple(c + [a]) for cell in cells for a in self.actions for c in cell]
            self._surface_index = np.full(len(self._surface_coords), -1, dtype=np.int64)
        index, lookup = self._surface_index, self.coder.iht.dictionary.get
        for k in np.flatnonzero(index < 0).tolist():
            found = lookup(self._surface_coords[k])
            if found is not None:
                index[k] = found
        w = np.append(np.asarray(self.w), self.w0)  # index -1: an unseen tile, at its initial weight
        q = w[index].reshape(nv * nx, len(self.actions), self.config.tilings).sum(axis=2)
        return -q.max(axis=1).reshape(nv, nx)

    # --- save and load ---------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        iht = self.coder.iht
        keys = np.array(list(iht.dictionary), dtype=np.int64).reshape(iht.count(), len(self.low) + 2)
        return {"weights": np.array(self.w, dtype=np.float64), "iht_keys": keys, "iht_overfull": iht.overfull}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        weights = np.asarray(state["weights"], dtype=np.float64)
        if weights.shape != (len(self.w),):
            raise ValueError(f"the saved weights are {weights.shape}; this agent has {len(self.w)} (iht_size)")
        keys = np.asarray(state["iht_keys"], dtype=np.int64)
        self.coder.iht = IHT.from_keys(len(self.w), keys.tolist(), int(state["iht_overfull"]))
        self.w = weights.tolist()
        self._cached, self._surface_coords = None, None
