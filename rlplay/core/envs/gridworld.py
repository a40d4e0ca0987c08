"""GridWorld: a gymnasium environment built from a scene's ASCII map.

States are cells numbered row by row (``row * ncols + col``), as in gymnasium's toy-text
worlds, so the bundled ``cliff`` and ``frozenlake`` scenes reproduce ``CliffWalking-v1`` and
``FrozenLake-v1`` exactly. The full transition model is exposed as ``P`` for model-based agents.

Wind (Sutton & Barto, Example 6.5) pushes the agent up by the strength of the column it moves
from: the move is made first (walls and edges stop it as usual), then the wind pushes it up cell
by cell, stopping under a wall or at the top edge. Stochastic wind (Exercise 6.10) is one less or
one more than a windy column's strength a third of the time each. King's moves (Exercise 6.9) add
the four diagonals, and optionally a ninth action that stays put.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec

from rlplay.core.world.scenes import STEPS, GridSpec, Scene, load_scene
from rlplay.core.world.teleport import TELEPORT

Transition = tuple[float, int, float, bool]  # (probability, next_state, reward, terminated)


class GridWorld(gym.Env):
    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, scene: str | Scene = "gridworld", render_mode: str | None = None,
                 max_steps: int | None = None) -> None:
        if isinstance(scene, str):
            scene = load_scene(scene)
        if not isinstance(scene.env, GridSpec):
            raise ValueError(f"{scene.source}: env.kind: expected a grid scene for GridWorld")
        self.scene = scene
        self.spec_grid: GridSpec = scene.env
        self.nrows, self.ncols = self.spec_grid.shape
        self.cells = [[self.spec_grid.legend[ch] for ch in row] for row in self.spec_grid.rows]
        self.kinds = np.array([[c.kind for c in row] for row in self.cells])
        self.start_state = next(i * self.ncols + j for i in range(self.nrows) for j in range(self.ncols)
                                if self.cells[i][j].kind == "start")
        self.max_steps = max_steps if max_steps is not None else scene.max_steps
        self.observation_space = spaces.Discrete(self.nrows * self.ncols)
        self.action_space = spaces.Discrete(len(self.spec_grid.actions))
        self.render_mode = render_mode
        self.P: dict[int, dict[int, list[Transition]]] = self._model()
        # Flat copies of P for a fast step(): deterministic outcomes skip the random draw.
        self._outcomes = [[P_sa for _, P_sa in sorted(self.P[s].items())] for s in range(self.observation_space.n)]
        self._cum = [[np.cumsum([o[0] for o in out]) for out in row] for row in self._outcomes]
        self.s = self.start_state
        self.elapsed = 0
        self.last_action: int | None = None

    # --- the model -------------------------------------------------------------------------
    def _move(self, i: int, j: int, direction: str, push: int = 0) -> tuple[int, float, bool]:
        di, dj = STEPS[direction]
        ni = min(max(i + di, 0), self.nrows - 1)
        nj = min(max(j + dj, 0), self.ncols - 1)
        if self.cells[ni][nj].kind == "wall":
            ni, nj = i, j
        bumped = (ni, nj) == (i, j) and direction != "stay"
        for _ in range(push):  # the wind, one cell at a time
            if ni == 0 or self.cells[ni - 1][nj].kind == "wall":
                break
            ni -= 1
        cell = self.cells[ni][nj]
        # A teleport cell's own reward is for leaving it; it is entered as floor is.
        reward = self.spec_grid.step_reward if cell.reward is None or cell.on_enter == TELEPORT else cell.reward
        if bumped and (ni, nj) == (i, j) and self.spec_grid.bump_reward is not None:
            reward = self.spec_grid.bump_reward
        if cell.on_enter == "restart":
            return self.start_state, reward, False
        return ni * self.ncols + nj, reward, cell.on_enter == "end"

    def _pushes(self, j: int) -> list[tuple[float, int]]:
        """(probability, cells pushed up) for a move from column j."""
        wind = self.spec_grid.wind
        strength = wind[j] if wind else 0
        if strength and self.spec_grid.stochastic_wind:
            return [(1 / 3, strength - 1), (1 / 3, strength), (1 / 3, strength + 1)]
        return [(1.0, strength)]

    def _model(self) -> dict[int, dict[int, list[Transition]]]:
        actions, slip = self.spec_grid.actions, self.spec_grid.slip
        P: dict[int, dict[int, list[Transition]]] = {}
        for i in range(self.nrows):
            for j in range(self.ncols):
                s = i * self.ncols + j
                cell = self.cells[i][j]
                P[s] = {}
                for a in range(len(actions)):
                    if cell.on_enter == "end":  # absorbing, as in FrozenLake
                        P[s][a] = [(1.0, s, 0.0, True)]
                        continue
                    if cell.on_enter == TELEPORT:  # every action lands on the target (Example 3.5)
                        ti, tj = cell.target
                        reward = self.spec_grid.step_reward if cell.reward is None else cell.reward
                        P[s][a] = [(1.0, ti * self.ncols + tj, reward, False)]
                        continue
                    # Intended move, or one of the two perpendicular ones (neighbours in `actions`).
                    moves = [(1.0 - slip if b == a else slip / 2.0, b) for b in ((a - 1) % 4, a, (a + 1) % 4)] if slip > 0 else [(1.0, a)]
                    P[s][a] = [(pm * pw, *self._move(i, j, actions[b], push)) for pm, b in moves for pw, push in self._pushes(j)]
        return P

    # --- gymnasium API ---------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        # The start is drawn as FrozenLake-v1's reset draws it (one uniform, the first start cell whose
        # cumulative probability exceeds it; there is one start), so the same seed gives the same stream.
        self.np_random.random()
        self.s = self.start_state
        self.elapsed = 0
        self.last_action = None
        return self.s, {"prob": 1.0}

    def step(self, action):
        out = self._outcomes[self.s][action]
        if len(out) == 1:
            p, s, r, term = out[0]
        else:
            k = int(np.searchsorted(self._cum[self.s][action], self.np_random.random(), side="right"))
            p, s, r, term = out[min(k, len(out) - 1)]
        self.s = s
        self.last_action = int(action)
        self.elapsed += 1
        trunc = self.max_steps is not None and self.elapsed >= self.max_steps and not term
        return s, r, term, trunc, {"prob": p}

    def render(self) -> str | None:
        if self.render_mode != "ansi":
            return None
        return self.ansi()

    def ansi(self, state: int | None = None) -> str:
        """The map as text with the agent drawn as ``A``."""
        s = self.s if state is None else state
        lines = []
        for i, row in enumerate(self.spec_grid.rows):
            chars = list(row)
            if s // self.ncols == i:
                chars[s % self.ncols] = "A"
            lines.append("".join(chars))
        return "\n".join(lines) + "\n"

    @property
    def spec(self) -> EnvSpec | None:
        """What ``gymnasium.make`` recorded, with the scene's step limit as ``max_episode_steps``
        (the env cuts episodes itself; wrappers, loggers and SB3's Monitor read the limit here)."""
        spec = self.__dict__.get("_spec")
        if spec is not None and spec.max_episode_steps != self.max_steps:
            spec = dataclasses.replace(spec, max_episode_steps=self.max_steps)
        return spec

    @spec.setter
    def spec(self, spec: EnvSpec | None) -> None:
        self._spec = spec

    # --- helpers for agents and views ------------------------------------------------------
    def position(self, state: int) -> tuple[int, int]:
        return divmod(int(state), self.ncols)

    @property
    def action_names(self) -> tuple[str, ...]:
        return self.spec_grid.actions
