"""The architecture rules a reader cannot see at a glance: what imports what, and file sizes."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import rlplay

PACKAGE = Path(rlplay.__file__).parent
CORE = PACKAGE / "core"


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_core_source_never_imports_textual():
    files = sorted(CORE.rglob("*.py"))
    assert len(files) > 10
    offenders = [str(p) for p in files if any(n == "textual" or n.startswith("textual.") for n in _imports(p))]
    assert offenders == []
    # Also any dynamic form (importlib.import_module("textual"), __import__).
    assert [str(p) for p in files if "textual" in p.read_text(encoding="utf-8")] == []


def _python(code: str) -> str:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_importing_every_core_module_loads_no_textual():
    out = _python(
        "import importlib, pkgutil, sys, rlplay.core as core\n"
        "names = [m.name for m in pkgutil.walk_packages(core.__path__, 'rlplay.core.')]\n"
        "for name in names: importlib.import_module(name)\n"
        "print(len(names), 'textual' in sys.modules, any(m.startswith('textual') for m in sys.modules))\n"
    )
    count, loaded, any_loaded = out.split()
    assert int(count) > 10 and loaded == "False" and any_loaded == "False"


def test_tabular_paths_never_import_torch():
    out = _python(
        "import sys, rlplay\n"
        "from rlplay.core.world.scenes import bundled_names, load_scene\n"
        "from rlplay.core.run.session import Session\n"
        "from rlplay.core import agents\n"
        "scenes = [load_scene(n) for n in bundled_names()]\n"
        "assert len(scenes) >= 6\n"
        "for algo in ('q-learning', 'sarsa', 'expected-sarsa', 'value-iteration'): agents.agent_class(algo)\n"
        "s = Session(load_scene('cliff'), algo='q-learning', seed=0); s.run(episodes=20); s.evaluate(2)\n"
        "v = Session(load_scene('frozenlake'), seed=0); v.run(steps=50)\n"
        "c = Session(load_scene('cartpole-tabular'), seed=0); c.run(episodes=3)\n"
        "import tempfile, os\n"
        "p = os.path.join(tempfile.mkdtemp(), 'a.rlplay'); s.save(p); Session.load(p).evaluate(1)\n"
        "print('torch' in sys.modules, 'textual' in sys.modules, s.stats.episodes)\n"
    )
    assert out == "False False 20"


def test_no_python_file_over_500_lines():
    files = sorted(PACKAGE.rglob("*.py"))
    assert len(files) > 10
    long = {str(p.relative_to(PACKAGE)): n for p in files if (n := len(p.read_text(encoding="utf-8").splitlines())) > 500}
    assert long == {}


def test_no_tui_module_imports_the_app_module():
    # The app imports its screens; a screen importing the app (even for a type) makes a cycle.
    # The screens use rlplay.tui.controls.AppControls instead.
    files = sorted((PACKAGE / "tui").rglob("*.py"))
    assert len(files) > 10
    importers = [str(p.relative_to(PACKAGE)) for p in files if "rlplay.tui.app" in _imports(p)]
    assert importers == []


def test_the_app_has_everything_the_screen_asks_of_it():
    from rlplay.core.run.session import Session
    from rlplay.core.world.scenes import load_scene
    from rlplay.tui.app import RlplayApp
    from rlplay.tui.controls import AppControls

    wanted = set(AppControls.__annotations__) | {n for n in vars(AppControls) if not n.startswith("_")}
    assert {"engine", "hand", "ask_save", "action_quit"} <= wanted
    app = RlplayApp(Session(load_scene("gridworld")))
    assert sorted(n for n in wanted if not hasattr(app, n)) == []
