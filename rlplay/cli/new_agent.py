"""``rlplay new-agent tabular|deep FILE.py``: a commented agent that runs as written."""

from __future__ import annotations

import argparse
import os


def run(args: argparse.Namespace) -> int:
    from rlplay.core.skeletons import skeleton
    from rlplay.core.errors import RlplayError
    from rlplay.core.paths import write_atomic

    path = args.file
    if not path.endswith(".py"):
        raise RlplayError(f"{path}: expected a file name ending in .py")
    if os.path.exists(path) and not args.force:
        raise RlplayError(f"{path}: already exists (--force writes over it)")
    cls = "MyAgent" if args.kind == "tabular" else "MyDeepAgent"
    text = skeleton(args.kind).replace("THIS_FILE.py", path)
    write_atomic(path, text.encode("utf-8"), RlplayError)
    scene = "cliff" if args.kind == "tabular" else "cartpole"
    print(f"wrote {path}: fill in learn(), then\n  rlplay play {scene} --algo {path}:{cls}")
    return 0
