"""Paths: the one folder a served user's paths must stay inside, and writing a file whole.

``rlplay serve`` runs one playground process per browser tab, as the person who started the
server, with ``RLPLAY_ROOT`` set to the served folder. In such a process every path a user types
(save, load, open a scene, the editor's save) goes through :func:`confine`, and a scene's
gymnasium id may not name a module to import (``module:Env``): the browser user must not be able
to read or write outside the folder, or make the process import code.

Every file rlplay writes (saved agents, scenes, a sweep's files) goes through :func:`write_atomic`.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from rlplay.core.errors import RlplayError

ROOT_ENV = "RLPLAY_ROOT"


class PathRefused(RlplayError):
    """A typed path that would leave the served folder."""


def served_root() -> Path | None:
    """The folder this process is confined to when served (``RLPLAY_ROOT``); None: not served."""
    value = os.environ.get(ROOT_ENV)
    return Path(value) if value else None


def confine(path: str | os.PathLike, root: str | os.PathLike) -> Path:
    """``path`` as a user typed it, resolved inside ``root``; PathRefused if it leads out.

    Refused: absolute paths, any ``..``, and symbolic links whose target is outside ``root``
    (checked on the fully resolved path, so a link anywhere along the way counts).
    """
    text = os.fspath(path).strip()
    if not text:
        raise PathRefused("expected a file name")
    typed = Path(text)
    if typed.is_absolute():
        raise PathRefused(f"{text}: absolute paths are refused here; expected a path inside the served folder")
    if ".." in typed.parts:
        raise PathRefused(f"{text}: '..' is refused here; expected a path inside the served folder")
    base = Path(root).resolve()
    full = (base / typed).resolve()
    if not full.is_relative_to(base):
        raise PathRefused(f"{text}: a symbolic link leads out of the served folder; expected a path inside it")
    if full == base:  # a write to it would start beside it, outside
        raise PathRefused(f"{text}: the served folder itself; expected a file name inside it")
    return full


def typed_path(text: str) -> str:
    """A path typed in the app: confined to the served folder when served, as typed otherwise."""
    root = served_root()
    return text if root is None else str(confine(text, root))


def typed_scene(text: str, bundled: list[str]) -> str:
    """A scene typed in the app: a bundled scene's name, or a file path (confined when served)."""
    root = served_root()
    if root is None or (text in bundled and not (root / text).exists()):
        return text
    return str(confine(text, root))


def refuse_module_id(env_id: str) -> str | None:
    """Why ``env_id`` may not be used in this process (a ``module:Env`` id when served), or None."""
    if ":" in env_id and served_root() is not None:
        module = env_id.split(":", 1)[0]
        return f"{env_id!r} names a module to import ({module}); refused when served: expected a registered id such as CartPole-v1"
    return None


def write_atomic(path: str | os.PathLike, data: str | bytes, error: type[RlplayError] = RlplayError) -> None:
    """Write ``data`` (text as UTF-8) to ``path`` through a temporary file beside it, flushed to
    disk, and a rename: a crash never leaves half a file. ``error`` says why not."""
    if isinstance(data, str):
        data = data.encode("utf-8")
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix=".rlplay-", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise error(f"{path}: cannot write here ({exc.strerror})") from None
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; what rlplay writes is an ordinary file
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise error(f"{path}: cannot write ({exc.strerror or exc})") from None
        raise


def refuse_agent_code(algo: str) -> str | None:
    """Why an algorithm naming code (``FILE.py:Class``, ``module:Class``) may not be used here, or None."""
    if ":" in algo and served_root() is not None:
        return f"{algo!r} names code to import; refused when served: expected a built-in algorithm such as q-learning"
    return None
