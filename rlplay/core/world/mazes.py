"""Generated open mazes: a square of floor with walls strewn at random, S top left, G bottom right.

Big worlds for benchmarks and tests (the bundled scenes are all small). The same size, wall share
and seed give the same maze; a draw that walls G off from S is drawn again.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from rlplay.core.world.scenes import Scene, parse_scene


def open_maze_map(size: int, walls: float = 0.15, seed: int = 0) -> list[str]:
    """Rows of ``size`` × ``size`` cells: ``#`` walls (a share ``walls`` of them), S, G and floor."""
    rng = np.random.default_rng(seed)
    while True:
        wall = rng.random((size, size)) < walls
        wall[0, 0] = wall[-1, -1] = False
        if _connected(wall):
            break
    rows = [["#" if w else "." for w in row] for row in wall]
    rows[0][0], rows[-1][-1] = "S", "G"
    return ["".join(row) for row in rows]


def _connected(wall: np.ndarray) -> bool:
    n = len(wall)
    seen = {(0, 0)}
    todo = deque(seen)
    while todo:
        i, j = todo.popleft()
        for ni, nj in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= ni < n and 0 <= nj < n and not wall[ni, nj] and (ni, nj) not in seen:
                seen.add((ni, nj))
                todo.append((ni, nj))
    return (n - 1, n - 1) in seen


def open_maze_scene(size: int, walls: float = 0.15, seed: int = 0, algo: str = "q-learning") -> Scene:
    """A scene around :func:`open_maze_map`: -1 per step, no step limit, the TD defaults."""
    text = (f'title = "Open maze {size}x{size}"\n'
            f'description = "{size}x{size} cells, {walls:.0%} walls at random (seed {seed})."\n'
            f'seed = 0\n\n[env]\nkind = "grid"\nstep_reward = -1.0\nmap = """\n'
            + "\n".join(open_maze_map(size, walls, seed)) + f'\n"""\n\n[agent]\nalgo = "{algo}"\n')
    return parse_scene(text, source=f"open-maze-{size}", name=f"open-maze-{size}")
