"""Algorithms named by the user: ``PATH.py:ClassName``, ``package.module:ClassName``, plugins.

The one resolver behind the registry's ``agent_class``/``require``. An agent file is compiled from
its text under its own path (tracebacks name the user's file and line) into a module of its own,
and the class is kept until the file changes (its size or modification time), so naming it costs
nothing per step: a session holds the class, not the name.

Runs that leave this process (sweep and race workers, Ray tasks) carry the file's text in their
``RunSpec`` (:func:`sources`); :func:`provide` installs it on the other side, so a worker never
needs the file on its disk. A ``module:Class`` must be importable on every machine, as rlplay is.
Plugins are the entry-point group ``rlplay.agents`` (name → ``module:Class``).
"""

from __future__ import annotations

import hashlib
import importlib
import inspect
import linecache
import os
import sys
import types
from dataclasses import is_dataclass
from typing import Any, Iterable

from rlplay.core.errors import RlplayError

PLUGIN_GROUP = "rlplay.agents"
PROTOCOL = "rlplay/core/agents/base.py"


class AgentCodeError(RlplayError):
    """Code named as an algorithm that cannot be used: ``FILE: what is wrong``, one line."""


def is_code(name: str) -> bool:
    """Whether ``name`` names code (a file or a module), not a built-in or plugin name."""
    return ":" in name


def is_file(name: str) -> bool:
    return is_code(name) and name.rpartition(":")[0].endswith(".py")


def file_path(name: str) -> str:
    """The absolute path of a ``PATH.py:Class`` name."""
    return os.path.abspath(os.path.expanduser(name.rpartition(":")[0]))


def absolute(name: str) -> str:
    """``name`` with its file made absolute (what a saved agent records); others unchanged."""
    return f"{file_path(name)}:{name.rpartition(':')[2]}" if is_file(name) else name


def recorded(name: str) -> dict[str, Any]:
    """What a saved agent records of its algorithm: the name, and for code its source and class."""
    if not is_code(name):
        return {"algo": name}
    source = file_path(name) if is_file(name) else name.rpartition(":")[0]
    return {"algo": absolute(name), "agent_source": {"path" if is_file(name) else "module": source,
                                                     "class": name.rpartition(":")[2]}}


def plugins() -> dict[str, str]:
    """Installed plugins: name -> ``module:Class`` (read once per call; entry points are cheap)."""
    from importlib.metadata import entry_points

    return {ep.name: ep.value for ep in entry_points(group=PLUGIN_GROUP)}


# --- agent files -----------------------------------------------------------------------------
_provided: dict[str, str] = {}  # path -> text shipped with a run (used instead of the disk)
_modules: dict[str, tuple[Any, types.ModuleType]] = {}  # path -> (the file's stamp, its module)


def provide(shipped: Iterable[tuple[str, str]]) -> None:
    """Use these (path, text) pairs for those paths instead of reading them (a worker's runs)."""
    for path, text in shipped:
        _provided[path] = text


def sources(name: str | None) -> tuple[tuple[str, str], ...]:
    """What a run naming ``name`` must carry to load it elsewhere: the agent file's (path, text)."""
    if not name or not is_file(name):
        return ()
    path = file_path(name)
    return ((path, _read(path, name)),)


def _read(path: str, name: str) -> str:
    if path in _provided:
        return _provided[path]
    try:
        with open(path, encoding="utf-8") as fh:
            return fh.read()
    except FileNotFoundError:
        raise AgentCodeError(f"{name.rpartition(':')[0]}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise AgentCodeError(f"{name.rpartition(':')[0]}: cannot read it ({exc.__class__.__name__})") from None


def _stamp(path: str) -> Any:
    if path in _provided:
        return ("provided", hash(_provided[path]))
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_mtime_ns, st.st_size)


def _file_module(name: str, fresh: bool = False) -> types.ModuleType:
    path = file_path(name)
    if fresh:  # a reload is of the file as it is now, not of the text a run was given
        _provided.pop(path, None)
    stamp = _stamp(path)
    cached = _modules.get(path)
    if cached is not None and cached[0] == stamp and stamp is not None and not fresh:
        return cached[1]
    text = _read(path, name)
    shown = name.rpartition(":")[0]
    try:
        code = compile(text, path, "exec", dont_inherit=True)
    except SyntaxError as exc:
        raise AgentCodeError(f"{shown}: line {exc.lineno}: syntax error: {exc.msg}") from None
    digest = hashlib.sha256(path.encode()).hexdigest()[:10]
    stem = "".join(c if c.isalnum() else "_" for c in os.path.splitext(os.path.basename(path))[0])
    module = types.ModuleType(f"rlplay_agent_{stem}_{digest}")
    module.__file__ = path
    # Tracebacks read lines through linecache: give it this text (a worker may not have the file).
    linecache.cache[path] = (len(text), None, text.splitlines(True), path)
    sys.modules[module.__name__] = module  # dataclasses look their module up while the file runs
    folder = os.path.dirname(path)
    added = folder not in sys.path
    if added:  # the file may import its neighbours, as a script would
        sys.path.insert(0, folder)
    try:
        exec(code, module.__dict__)
    except Exception as exc:
        raise AgentCodeError(f"{shown}: {_where(exc, path)}{exc.__class__.__name__}: {exc}") from None
    finally:
        if added and folder in sys.path:
            sys.path.remove(folder)
    _modules[path] = (stamp, module)
    return module


def _where(exc: BaseException, path: str) -> str:
    """``line N: `` of the deepest frame in ``path``, if the error passed through it."""
    line = None
    tb = exc.__traceback__
    while tb is not None:
        if tb.tb_frame.f_code.co_filename == path:
            line = tb.tb_lineno
        tb = tb.tb_next
    return f"line {line}: " if line else ""


# --- the resolver ----------------------------------------------------------------------------
def load(name: str, builtins: dict[str, str], *, fresh: bool = False) -> type:
    """The agent class ``name`` names; AgentCodeError (one line) if it cannot be used.

    ``fresh``: run an agent file again even if it did not change (the playground's reload).
    """
    if name in builtins:
        target = builtins[name]
        module, _, cls = target.partition(":")
        return getattr(importlib.import_module(module), cls)
    from rlplay.core.paths import refuse_agent_code

    refused = refuse_agent_code(name)
    if refused:  # a served tab never imports code a visitor named
        raise AgentCodeError(refused)
    if not is_code(name):
        found = plugins().get(name)
        if found is None:
            raise AgentCodeError(f"unknown algorithm {name!r}; expected one of {', '.join(builtins)}, "
                                 "or FILE.py:Class, or module:Class")
        return _checked(_module_class(found, where=f"plugin {name} ({found})"), found)
    if is_file(name):
        module = _file_module(name, fresh=fresh)
        shown = name.rpartition(":")[0]
        return _named(_checked(_attribute(module, name, shown), shown), name)
    return _named(_checked(_module_class(name, where=name.rpartition(":")[0]), name.rpartition(":")[0]), name)


def _named(cls: type, name: str) -> type:
    if not isinstance(getattr(cls, "algo", None), str):  # messages name the algorithm by it
        cls.algo = name  # type: ignore[attr-defined]
    return cls


def _module_class(target: str, where: str) -> Any:
    module_name, _, cls = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        raise AgentCodeError(f"{where}: no module named {exc.name!r}") from None
    except SyntaxError as exc:
        raise AgentCodeError(f"{where}: {exc.filename} line {exc.lineno}: syntax error: {exc.msg}") from None
    except Exception as exc:
        raise AgentCodeError(f"{where}: importing it raised {exc.__class__.__name__}: {exc}") from None
    return _attribute(module, target, where)


def _attribute(module: types.ModuleType, name: str, where: str) -> Any:
    cls_name = name.rpartition(":")[2]
    if not cls_name.isidentifier():
        raise AgentCodeError(f"{where}: expected NAME:ClassName, got {name!r}")
    found = getattr(module, cls_name, None)
    if found is None:
        classes = [k for k, v in vars(module).items() if inspect.isclass(v) and _is_agent(v) and v.__module__ == module.__name__]
        hint = f" (it defines {', '.join(classes)})" if classes else ""
        raise AgentCodeError(f"{where}: no class {cls_name}{hint}")
    return found


def _is_agent(cls: type) -> bool:
    from rlplay.core.agents.base import Agent

    return issubclass(cls, Agent)


def _checked(cls: Any, where: str) -> type:
    """``cls`` if it implements the agent protocol; else one line saying what it lacks."""
    name = getattr(cls, "__name__", repr(cls))
    if not inspect.isclass(cls):
        raise AgentCodeError(f"{where}: {name} is not a class")
    if not _is_agent(cls):
        raise AgentCodeError(f"{where}: {name} must subclass rlplay.core.agents.Agent "
                             f"(or TabularAgent, DeepAgent): the agent protocol of {PROTOCOL}")
    missing = sorted(getattr(cls, "__abstractmethods__", ()))
    if missing:
        raise AgentCodeError(f"{where}: {name} does not implement {', '.join(missing)} (the agent protocol of {PROTOCOL})")
    config = getattr(cls, "Config", None)
    if not (inspect.isclass(config) and is_dataclass(config)):
        raise AgentCodeError(f"{where}: {name}.Config must be a dataclass of hp(...) fields")
    return cls
