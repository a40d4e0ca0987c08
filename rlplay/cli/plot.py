"""``rlplay plot``: learning curves from sweep folders and metrics files, as a figure."""

from __future__ import annotations

from typing import Any

from rlplay.core.errors import RlplayError


def run(args: Any) -> int:
    from rlplay.core.sweep.figure import load_groups, plot, reference_lines

    if args.smooth < 1:
        raise RlplayError(f"--smooth: expected a whole number >= 1, got {args.smooth}")
    solved = optimum = None
    if args.scene:
        solved, optimum = reference_lines(args.scene)
    path = plot(load_groups(args.runs), args.out, x=args.x, smooth=args.smooth, title=args.title,
                solved=solved, optimum=optimum)
    print(f"figure: {path}")
    return 0


