"""``rlplay plot``: learning curves from sweep folders and metrics files, as a figure."""

from __future__ import annotations

from typing import Any

from rlplay.core.errors import RlplayError


def run(args: Any) -> int:
    from rlplay.core.sweep.figure import load_groups, plot

    if args.smooth < 1:
        raise RlplayError(f"--smooth: expected a whole number >= 1, got {args.smooth}")
    solved = optimum = None
    if args.scene:
        solved, optimum = scene_lines(args.scene)
    path = plot(load_groups(args.runs), args.out, x=args.x, smooth=args.smooth, title=args.title,
                solved=solved, optimum=optimum)
    print(f"figure: {path}")
    return 0


def scene_lines(ref: Any) -> tuple[float | None, float | None]:
    """A scene's (a name, a path or a Scene) solved level and, where it has a model, its exact optimum."""
    from rlplay.core.run.session import Session
    from rlplay.core.world.scenes import load_scene

    session = Session(load_scene(ref) if isinstance(ref, str) else ref)
    try:
        found = session.optimum()
        return session.scene.solved, found.best_return if found is not None else None
    finally:
        session.close()
