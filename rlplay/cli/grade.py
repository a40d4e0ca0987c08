"""``rlplay grade FILE.py:Class --as ALGO``: the checks' table, a hint under each failure; exit 0 if all pass."""

from __future__ import annotations

import argparse


def run(args: argparse.Namespace) -> int:
    from rlplay.core.grade.runner import grade

    checks = grade(args.agent, args.reference, seed=args.seed)
    print(f"Grading {args.agent} as {args.reference}")
    width = max(len(c.name) for c in checks) + 2
    for c in checks:
        print(f"{'PASS' if c.passed else 'FAIL'}  {c.name:<{width}}{c.detail}")
        if not c.passed and c.hint:
            print(f"{'':6}hint: {c.hint}")
    passed = sum(c.passed for c in checks)
    print(f"{passed}/{len(checks)} checks passed")
    return 0 if passed == len(checks) else 1
