"""The files of ``rlplay edit``: what it opens (a new world: :data:`NEW_WORLD`), where a save may go.

Every path the editor writes goes through :func:`save_target`: it never overwrites a bundled
scene or another file, and when served it stays inside the served folder.
"""

from __future__ import annotations

from pathlib import Path

from rlplay.core.errors import RlplayError
from rlplay.core.paths import typed_path
from rlplay.core.world.scenes import is_bundled, read_text, resolve

NEW_WORLD = '''# Made with `rlplay edit`. Paint cells with . # S G H C; see README.md, "Scenes".
title = "New world"
description = "A small room: walk from S to G. Every step costs 1."
seed = 0
max_steps = 100

[env]
kind = "grid"
step_reward = -1.0
map = """
S......
.......
.......
......G
"""

[agent]
algo = "q-learning"
alpha = 0.5
gamma = 0.95
epsilon = 0.1

[train]
episodes = 200
'''


def opening(ref: str | None) -> tuple[str, str, Path | None, bool]:
    """What editing ``ref`` starts from: (TOML text, name, the file a save goes to, bundled)."""
    if ref is None:
        return NEW_WORLD, "new-world", None, False
    if ref.endswith(".toml") and not Path(ref).exists():
        return NEW_WORLD, Path(ref).stem, Path(ref), False
    path = resolve(ref)
    text = read_text(path)
    bundled = is_bundled(path)
    return text, path.stem, None if bundled else path, bundled


def save_target(typed: str, *, editing: Path | None = None) -> Path:
    """The file a typed save path means, or RlplayError saying why not.

    Adds ``.toml``; refuses a bundled scene (offering a free name), a missing folder, and any
    existing file but the one being edited. Every path the editor writes goes through here.
    """
    text = typed.strip()
    if not text:
        raise RlplayError("save: expected a file name")
    text = typed_path(text)  # served: inside --root or refused (PathRefused)
    path = Path(text)
    if path.suffix != ".toml":
        path = path.with_name(path.name + ".toml")
    if is_bundled(path):
        raise RlplayError(f"{text}: a bundled scene is never overwritten; save as {free_path(Path(path.name))} instead")
    if not path.parent.is_dir():
        raise RlplayError(f"{text}: no such folder {str(path.parent)!r}")
    if path.exists() and (editing is None or path.resolve() != editing.resolve()):
        raise RlplayError(f"{text}: the file exists; save as {free_path(path)} or delete it first")
    return path


def free_path(path: Path) -> Path:
    """``path``, or ``name-2.toml``, ``name-3.toml``, ... : the first that does not exist."""
    n = 2
    candidate = path
    while candidate.exists() or is_bundled(candidate):
        candidate = path.with_name(f"{path.stem}-{n}{path.suffix}")
        n += 1
    return candidate
