"""``rlplay scenes`` (the bundled scenes) and ``rlplay check`` (validate scene files)."""

from __future__ import annotations

import argparse
import sys


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from rlplay.core.world.scenes import GridSpec, bundled_names, load_scene

    table = Table(box=None, header_style="bold")
    for col in ("name", "title", "env", "algorithm"):
        table.add_column(col)
    for name in bundled_names():
        s = load_scene(name)
        env = f"grid {s.env.shape[0]}×{s.env.shape[1]}" if isinstance(s.env, GridSpec) else s.env.id
        table.add_row(name, s.title, env, s.algo)
    Console().print(table)
    return 0


def check(args: argparse.Namespace) -> int:
    from rlplay.core.errors import RlplayError
    from rlplay.core.world.scenes import load_scene

    bad = 0
    for ref in args.scenes:
        try:
            scene = load_scene(ref)
        except RlplayError as exc:
            print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
            bad += 1
        else:
            print(f"ok: {scene.source} ({scene.title})")
    return 2 if bad else 0
