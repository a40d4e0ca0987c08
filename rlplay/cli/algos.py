"""``rlplay algos``: every algorithm there is, where it comes from, its summary and update rule."""

from __future__ import annotations

import argparse


def run(args: argparse.Namespace) -> int:
    from rlplay.core import agents
    from rlplay.core.errors import RlplayError

    rows = []
    for name in [*agents.names(), *args.names]:
        try:
            cls = agents.agent_class(name)
        except RlplayError as exc:
            if name in args.names:  # asked for by name: say why not, as every command does
                raise
            rows.append((name, agents.origin(name), f"cannot load: {exc}", ""))
            continue
        rows.append((name, agents.origin(name), cls.summary, cls.update_rule))
    width = max(len(name) for name, *_ in rows) + 2
    for name, origin, summary, rule in rows:
        print(f"{name:<{width}}{summary}  ({origin})")
        if rule:
            print(f"{'':<{width}}{rule}")
    return 0
