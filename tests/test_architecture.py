"""The architecture rules a reader cannot see at a glance: what imports what, and file sizes."""

from __future__ import annotations

import ast
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest
from import_graph import Edge, describe_cycles, graph, import_edges, module_files, shortest_cycle, strongly_connected

import rlplay

PACKAGE = Path(rlplay.__file__).parent
CORE = PACKAGE / "core"
MAX_LINES = 400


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


def test_no_python_file_over_400_lines():
    files = sorted(PACKAGE.rglob("*.py"))
    assert len(files) > 10
    long = {str(p.relative_to(PACKAGE)): n for p in files if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert long == {}, f"modules over {MAX_LINES} lines: {long}"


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


# --- Import cycles -------------------------------------------------------------------------------
# The graph is read from the source with ast (tests/support/import_graph.py): module-level and
# function-level imports both count (a function-level import still runs, and still ties the two
# modules together), `if TYPE_CHECKING:` blocks do not (they never run).


def package_modules() -> dict[str, Path]:
    files = module_files(PACKAGE, "rlplay")
    # rlplay.scenes lives in scenes/ (pyproject's package-dir), not under rlplay/.
    scenes = Path(importlib.util.find_spec("rlplay.scenes").origin).parent
    if scenes != PACKAGE / "scenes":
        files.update(module_files(scenes, "rlplay.scenes"))
    return files


def test_no_import_cycles_among_rlplay_modules():
    files = package_modules()
    edges = import_edges(files, base=PACKAGE.parent)
    assert len(files) > 50 and len(edges) > 200  # the reader found the package and its imports
    cycles = describe_cycles(edges)
    assert cycles == [], "import cycles (module (file:line of its import) -> ...):\n" + "\n".join(cycles)


def _toy_package(root: Path, files: dict[str, str]) -> dict[str, Path]:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return module_files(root / "toy", "toy")


def test_the_import_graph_reader_on_a_toy_package(tmp_path):
    files = _toy_package(tmp_path, {
        "toy/__init__.py": "from toy.a import A\nfrom toy import b\n",
        "toy/a.py": "import os\nimport toy.sub.c\nA = 1\n",
        "toy/b.py": (
            "from typing import TYPE_CHECKING\nimport typing\n"
            "if TYPE_CHECKING:\n    from toy.sub import c\n"
            "if typing.TYPE_CHECKING:\n    import toy.a\nelse:\n    from toy.sub.d import D\n"
            "def f():\n    from .a import A\n    return A\n"
            "class K:\n    from toy import helper_name\n"
            "try:\n    from toy.missing import x\nexcept ImportError:\n    pass\n"
        ),
        "toy/sub/__init__.py": "from .c import C\nfrom . import d\nfrom toy.sub import C as again\n",
        "toy/sub/c.py": "from ..b import f\nC = 1\n",
        "toy/sub/d.py": "from .. import a\nfrom ...elsewhere import nothing\nD = 1\n",
    })
    assert set(files) == {"toy", "toy.a", "toy.b", "toy.sub", "toy.sub.c", "toy.sub.d"}
    edges = import_edges(files)
    assert {(e.source, e.target) for e in edges} == {
        ("toy", "toy.a"), ("toy", "toy.b"),  # from toy import b: b is a module
        ("toy.a", "toy.sub.c"),  # import toy.sub.c; os is not the package's
        ("toy.b", "toy.sub.d"),  # the else of TYPE_CHECKING runs; its if does not
        ("toy.b", "toy.a"),  # inside a function, relative
        ("toy.b", "toy"),  # inside a class; helper_name is no module: the package's __init__
        ("toy.sub", "toy.sub.c"), ("toy.sub", "toy.sub.d"),  # its own name (toy.sub) is no edge
        ("toy.sub.c", "toy.b"),  # two dots up from a module
        ("toy.sub.d", "toy.a"),
    }
    assert {e.where for e in edges if e.source == "toy.b" and e.target == "toy.a"} == {f"{files['toy.b']}:10"}
    # toy.b -> toy.sub.d -> toy.a -> toy.sub.c -> toy.b, and toy.b -> toy -> toy.a: one tangle.
    # toy.sub imports two of them, but nothing it imports leads back to it: it is on no cycle.
    assert strongly_connected(graph(edges)) == [["toy", "toy.a", "toy.b", "toy.sub.c", "toy.sub.d"]]


def test_the_cycle_finder_finds_every_cycle_and_nothing_else():
    # A DAG with diamonds and a long chain: no cycle, however many paths meet.
    dag = {"a": {"b", "c"}, "b": {"d"}, "c": {"d"}, "d": {"e"}, "e": set(), "f": {"a", "e"}}
    assert strongly_connected(dag) == []
    # Two separate cycles, modules leading into them and out of them that are on neither.
    g = {"in": {"x"}, "x": {"y", "out"}, "y": {"x"}, "out": set(),
         "p": {"q"}, "q": {"r"}, "r": {"p", "leaf"}, "leaf": set(), "self": {"self"}}
    assert strongly_connected(g) == [["p", "q", "r"], ["x", "y"]]
    assert shortest_cycle(g, ["p", "q", "r"]) == ["p", "q", "r", "p"]
    assert shortest_cycle(g, ["x", "y"]) == ["x", "y", "x"]
    # A figure of eight is one tangle; the cycle shown is a shortest one through it.
    eight = {"m": {"n"}, "n": {"m", "o"}, "o": {"n"}}
    assert strongly_connected(eight) == [["m", "n", "o"]]
    assert shortest_cycle(eight, ["m", "n", "o"]) == ["m", "n", "m"]
    # Deeper than Python's recursion limit: one cycle of 5000 modules, found without recursion.
    ring = {f"r{i:05}": {f"r{(i + 1) % 5000:05}"} for i in range(5000)}
    assert [len(c) for c in strongly_connected(ring)] == [5000]
    with pytest.raises(ValueError):
        shortest_cycle(dag, ["a", "b"])


def test_cycles_are_reported_with_the_file_and_line_of_each_import():
    edges = [Edge("pkg.runner", "pkg.local", "runner.py:75"), Edge("pkg.local", "pkg.runner", "local.py:22"),
             Edge("pkg.runner", "pkg.ray", "runner.py:72"), Edge("pkg.ray", "pkg.runner", "ray.py:19"),
             Edge("pkg.cli", "pkg.runner", "cli.py:3")]
    assert describe_cycles(edges) == [
        "pkg.local (local.py:22) -> pkg.runner (runner.py:75) -> pkg.local",
        "pkg.ray (ray.py:19) -> pkg.runner (runner.py:72) -> pkg.ray"]
    assert describe_cycles(edges[:1] + edges[2:3] + edges[4:]) == []
    # A ring of three, entered from outside: shown once, from its first module, not once per module.
    ring = [Edge("a", "b", "a:1"), Edge("b", "c", "b:1"), Edge("c", "a", "c:1"), Edge("z", "a", "z:1")]
    assert describe_cycles(ring) == ["a (a:1) -> b (b:1) -> c (c:1) -> a"]


# --- The command line ----------------------------------------------------------------------------


def test_only_the_dispatch_table_reaches_a_command_module():
    # rlplay/cli/<command>.py: each imported only when its command runs, by name from the lazy
    # table in rlplay/cli/__init__.py. What they share (rlplay.cli.flags, the parser in
    # rlplay.cli.parser, ...) are modules of the package that are not commands.
    from rlplay.cli import COMMANDS

    commands = {f"rlplay.cli.{target.partition(':')[0]}" for target in COMMANDS.values()}
    modules = {f"rlplay.cli.{p.stem}" for p in (PACKAGE / "cli").glob("*.py") if p.stem != "__init__"}
    assert len(commands) > 8 and commands <= modules  # every command in the table has its module
    # The rest are what commands share (flags, the parser, Ctrl-C handling, ...): never a command.
    assert "rlplay.cli.flags" in modules - commands and "rlplay.cli.parser" in modules - commands
    files = package_modules()
    edges = import_edges(files, base=PACKAGE.parent)
    # No static import of a command anywhere, rlplay/cli/__init__.py included (its table is lazy).
    assert [f"{e.where}: {e.source} imports {e.target}" for e in edges if e.target in commands] == []
    # From their own package, commands take only what is shared, never the table itself.
    assert [f"{e.where}: {e.source} imports {e.target}" for e in edges if e.source in commands
            and e.target == "rlplay.cli"] == []
    # Nor by name (importlib.import_module("rlplay.cli.train")) from anywhere but the table.
    named = re.compile(r"\brlplay\.cli\.(\w+)")
    by_name = [f"{path.relative_to(PACKAGE.parent)}: {node.value!r}" for module, path in files.items() if module != "rlplay.cli"
               for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
               if isinstance(node, ast.Constant) and isinstance(node.value, str)
               and any(f"rlplay.cli.{m}" in commands for m in named.findall(node.value))]
    assert by_name == []


def test_the_help_of_every_command_imports_no_numpy_gymnasium_or_torch():
    # Every command pays for what building the parser imports: `rlplay --help` must stay instant.
    out = _python(
        "import sys\n"
        "from rlplay.cli import main\n"
        "for argv in (['--help'], ['new-agent', '--help'], ['grade', '--help'], ['challenge', '--help'], ['tune', '--help']):\n"
        "    try:\n"
        "        main(argv)\n"
        "    except SystemExit:\n"
        "        pass\n"
        "print(file=sys.stderr)\n"
        "sys.stdout = sys.__stdout__\n"
        "print(*[m in sys.modules for m in ('numpy', 'gymnasium', 'torch', 'textual')])\n"
    )
    assert out.splitlines()[-1] == "False False False False"
