"""Who imports whom inside a package, read with ``ast`` (nothing is imported), and its cycles.

Every import statement counts, wherever it is: at module level, inside a function or a class,
inside ``try``; except the body of an ``if TYPE_CHECKING:`` (or ``typing.TYPE_CHECKING``) block,
which never runs. Relative imports are resolved. ``from X import Y`` is an edge to ``X.Y`` when
``X.Y`` is a module of the package, else to ``X``; ``import X.Y`` to ``X.Y``. A package's
``__init__.py`` is the package itself. Imports of modules outside the package are not edges, and
neither is a module importing itself (``from rlplay.core.agents import x`` in its ``__init__``).
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Edge:
    source: str  # the importing module
    target: str  # the module imported
    where: str  # "path:line" of the import statement


def module_files(root: Path, name: str) -> dict[str, Path]:
    """Every module of the package ``name`` whose folder is ``root``: dotted name -> file."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = [name, *path.relative_to(root).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or \
           (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _import_nodes(tree: ast.AST):
    """The Import/ImportFrom nodes that can run: everything but ``if TYPE_CHECKING:`` bodies."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
            continue
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            stack.extend(node.orelse)  # the else branch does run
            continue
        stack.extend(ast.iter_child_nodes(node))


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    """The absolute module an ImportFrom names (``from ..x import y`` in a.b.c -> a.x)."""
    if node.level == 0:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    if node.level > 1:
        base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def import_edges(files: dict[str, Path], base: Path | None = None) -> list[Edge]:
    """Every import of one module of ``files`` by another (see the module's docstring); each
    edge's file named relative to ``base`` when given."""
    known = set(files)
    edges = []
    for module, path in files.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        is_package = path.name == "__init__.py"
        for node in _import_nodes(tree):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                named = _resolve(module, is_package, node)
                for alias in node.names:
                    full = f"{named}.{alias.name}"
                    targets.append(full if full in known else named)
            for target in targets:
                if target in known and target != module:
                    shown = path.relative_to(base) if base is not None else path
                    edges.append(Edge(module, target, f"{shown}:{node.lineno}"))
    return edges


def graph(edges: list[Edge]) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for e in edges:
        out.setdefault(e.source, set()).add(e.target)
        out.setdefault(e.target, set())
    return out


def strongly_connected(g: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components with more than one module, each sorted, the list sorted.

    Iterative (no recursion limit). A module in one of these is on an import cycle; one not in any
    is on none (self-edges are not cycles here).
    """
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found = []
    for root in sorted(g):
        if root in index:
            continue
        work = [(root, iter(sorted(g[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(g.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return sorted(found)


def shortest_cycle(g: dict[str, set[str]], component: list[str], start: str | None = None) -> list[str]:
    """One shortest cycle through ``start`` (default: the component's first module) inside the
    component, as [start, ..., start]."""
    members = set(component)
    start = component[0] if start is None else start
    previous: dict[str, str] = {}
    frontier = [start]
    while frontier:
        following = []
        for node in frontier:
            for child in sorted(g.get(node, ())):
                if child not in members:
                    continue
                if child == start:
                    path = [node]
                    while path[-1] != start:
                        path.append(previous[path[-1]])
                    return [*reversed(path), start]
                if child not in previous:
                    previous[child] = node
                    following.append(child)
        frontier = following
    raise ValueError(f"no cycle through {start} inside {component}")


def describe_cycles(edges: list[Edge]) -> list[str]:
    """The import cycles, one a line, each import with its file and line: per tangle (strongly
    connected component), a shortest cycle through each of its modules, every cycle once."""
    g = graph(edges)
    where = {}
    for e in edges:
        where.setdefault((e.source, e.target), e.where)
    lines = []
    for component in strongly_connected(g):
        covered: set[str] = set()
        for start in component:
            if start in covered:
                continue
            cycle = shortest_cycle(g, component, start)
            covered.update(cycle)
            lines.append(" -> ".join(f"{a} ({where[a, b]})" for a, b in zip(cycle, cycle[1:])) + f" -> {start}")
    return lines
