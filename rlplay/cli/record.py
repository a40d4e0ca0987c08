"""``rlplay record``: a saved agent's greedy episodes as an asciinema cast or an animated GIF."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

from rlplay.core.errors import RlplayError


def run(args: Any) -> int:
    from rlplay.core.run.recording import cast_text, gif_bytes, greedy_snapshots
    from rlplay.core.run.session import Session
    from rlplay.core.paths import write_atomic

    kind = os.path.splitext(args.out)[1].lower()
    if kind not in (".cast", ".gif"):
        raise RlplayError(f"--out {args.out}: expected a file ending in .cast or .gif")
    size = re.fullmatch(r"(\d+)x(\d+)", args.size)
    if not size or int(size[1]) < 20 or int(size[2]) < 8:
        raise RlplayError(f"--size {args.size}: expected COLSxROWS, at least 20x8, e.g. 80x24")
    if args.episodes < 1:
        raise RlplayError(f"--episodes: expected a whole number >= 1, got {args.episodes}")
    if args.fps <= 0:
        raise RlplayError(f"--fps: expected a number > 0, got {args.fps:g}")
    if not os.path.isdir(os.path.dirname(os.path.abspath(args.out))):
        raise RlplayError(f"--out {args.out}: no such folder")
    if kind == ".gif":
        from rlplay.core.run.recording import find_font

        find_font()
    session = Session.load(args.load)
    if args.scene:
        from rlplay.core.world.scenes import load_scene

        scene = load_scene(args.scene)
        if scene.text != session.scene.text:  # the agent is played where it learned, or where asked
            loaded = session
            session = Session(scene, algo=loaded.algo, params=loaded.params, seed=loaded.seed)
            session.agent.load_state_dict(loaded.agent.state_dict())
            session.publish()
    width, height = int(size[1]), int(size[2])
    from rlplay.tui.recorder import record_screens

    steps = list(greedy_snapshots(session, args.episodes, args.seed))
    screens = record_screens(session, steps, (width, height))
    title = f"{session.scene.title} · {session.algo}"
    data = cast_text(screens, width, height, args.fps, title) if kind == ".cast" else gif_bytes(screens, width, height, args.fps)
    write_atomic(Path(args.out), data)
    returns = [s.ret for s in steps if s.done]
    print(f"recorded {len(returns)} episodes ({len(screens)} frames), returns {', '.join(f'{r:g}' for r in returns)}: {args.out}")
    return 0
