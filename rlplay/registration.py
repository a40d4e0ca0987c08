"""``gymnasium.make("rlplay/GridWorld-v0", scene=...)`` after ``import rlplay``, without ``import
rlplay`` importing gymnasium (and numpy): every command, ``rlplay --help`` too, would pay ~0.3 s.

If gymnasium is already imported, the env is registered at once. If not, a finder on
``sys.meta_path`` waits for gymnasium's own import and registers the env as soon as gymnasium has
run, so it is there before anyone can call ``gymnasium.make``. ``gymnasium.make("rlplay:rlplay/GridWorld-v0")``
works too (gymnasium imports ``rlplay`` first).
"""

from __future__ import annotations

import sys
# No imports beyond sys: this runs on every `rlplay` command (importlib.abc, typing cost more than it does).


ENV_ID = "rlplay/GridWorld-v0"
# The book's worlds that are not grids, by gymnasium id (scenes name them with kind = "gym"; their
# modules load only when made).
BOOK_ENVS = {
    "rlplay/RandomWalk1000-v0": "rlplay.core.envs.random_walk_1000:RandomWalk1000",
    "rlplay/ShortCorridor-v0": "rlplay.core.envs.short_corridor:ShortCorridor",
    "rlplay/Bandit-v0": "rlplay.core.envs.bandit:Bandit",
    "rlplay/RandomWalk-v0": "rlplay.core.envs.random_walk:RandomWalk",
    "rlplay/Gambler-v0": "rlplay.core.envs.gambler:Gambler",
    "rlplay/CarRental-v0": "rlplay.core.envs.car_rental:CarRental",
    "rlplay/MaxBias-v0": "rlplay.core.envs.max_bias:MaxBias",
}


def register(gym: object) -> None:
    """Register the grid world and the book's worlds with ``gym`` (the gymnasium module) unless
    they are there. Nothing of rlplay is imported here: gymnasium may be being imported by rlplay.core itself."""
    for env_id, entry_point in {ENV_ID: "rlplay.core.envs.gridworld:GridWorld", **BOOK_ENVS}.items():
        if env_id not in gym.registry:  # type: ignore[attr-defined]
            gym.register(id=env_id, entry_point=entry_point)  # type: ignore[attr-defined]


class _ThenRegister:
    """gymnasium's own loader, then the registration."""

    def __init__(self, loader: object) -> None:
        self._loader = loader

    def create_module(self, spec: object) -> object:
        return self._loader.create_module(spec)

    def exec_module(self, module: object) -> None:
        self._loader.exec_module(module)
        register(module)

    def __getattr__(self, name: str) -> object:  # resources, source, ...: the real loader's
        return getattr(self._loader, name)


class _OnGymnasiumImport:
    """A finder for ``sys.meta_path``: gymnasium's spec, as the finders after it find it, with
    :class:`_ThenRegister` for its loader."""

    def find_spec(self, name: str, path: object = None, target: object = None) -> object:
        if name != "gymnasium":
            return None
        sys.meta_path.remove(self)  # once
        for finder in sys.meta_path:
            spec = finder.find_spec(name, path, target) if hasattr(finder, "find_spec") else None
            if spec is not None:
                if spec.loader is not None:
                    spec.loader = _ThenRegister(spec.loader)
                return spec
        return None


def register_on_first_use() -> None:
    if "gymnasium" in sys.modules:
        register(sys.modules["gymnasium"])
    elif not any(isinstance(finder, _OnGymnasiumImport) for finder in sys.meta_path):
        sys.meta_path.insert(0, _OnGymnasiumImport())
