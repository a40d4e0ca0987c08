"""The gaps between the playground's redraws while it trains flat out, and what fills them.

For each case the app (120 x 36, its worker training flat out) is watched for --seconds: the
intervals between two redraws (median, p95, max), the time of each frame painted (the
compositor's refresh) and of each garbage collection in the UI process, and, for every gap over
120 ms, the frames and collections inside it. This is how the full collections (130 ms on a
120 x 120 maze) were found to be the longest gaps (rlplay.tui.collector).

    python benchmarks/ui_gaps.py [--seconds 5] [--cases 20,120,cliff,cartpole:dqn]

Run it with another tree's Python to time that tree (the code before a change).
"""

from __future__ import annotations

import argparse
import asyncio
import gc
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from textual.screen import Screen  # noqa: E402
from ui_throughput import percentile, steps_of  # noqa: E402

from rlplay.core.run.session import Session  # noqa: E402
from rlplay.core.world.mazes import open_maze_scene  # noqa: E402
from rlplay.core.world.scenes import load_scene  # noqa: E402
from rlplay.tui.app import RlplayApp  # noqa: E402

FRAMES: list[tuple[float, float]] = []  # (start, seconds) of each frame painted
COLLECTIONS: list[tuple[float, float, int]] = []  # (start, seconds, generation)


def _watch() -> None:
    refresh = Screen._compositor_refresh

    def timed(self: Screen) -> None:
        t0 = time.perf_counter()
        try:
            refresh(self)
        finally:
            FRAMES.append((t0, time.perf_counter() - t0))

    Screen._compositor_refresh = timed  # type: ignore[method-assign]
    started: list[float] = []

    def collection(phase: str, info: dict) -> None:
        if phase == "start":
            started.append(time.perf_counter())
        elif started:
            t0 = started.pop()
            COLLECTIONS.append((t0, time.perf_counter() - t0, info["generation"]))

    gc.callbacks.append(collection)


async def watch(case: str, seconds: float) -> None:
    name, _, algo = case.partition(":")
    scene = open_maze_scene(int(name)) if name.isdigit() else load_scene(name)
    app = RlplayApp(Session(scene, algo=algo or "q-learning", seed=0))
    async with app.run_test(size=(120, 36)) as pilot:
        await pilot.pause()
        app.toggle_training()
        while steps_of(app) == 0:
            await asyncio.sleep(0.005)
        await asyncio.sleep(1)  # past the start: the optimum found, the worker flat out
        FRAMES.clear()
        COLLECTIONS.clear()
        app.main.redraws.clear()
        await asyncio.sleep(seconds)
        marks = list(app.main.redraws)
        app.exit()
    gaps = sorted(b - a for a, b in zip(marks, marks[1:]))
    frames = sorted(d for _, d in FRAMES)
    print(f"{case:<14} {len(marks) / seconds:5.1f} redraws/s; between them p50 {1000 * percentile(gaps, 0.5):.0f}, "
          f"p95 {1000 * percentile(gaps, 0.95):.0f}, max {1000 * gaps[-1]:.0f} ms")
    print(f"{'':<14} frames painted p50 {1000 * percentile(frames, 0.5):.0f}, p95 {1000 * percentile(frames, 0.95):.0f} ms, "
          f"{100 * sum(frames) / seconds:.0f}% of a core; {len(COLLECTIONS)} collections "
          f"({sum(g == 2 for *_, g in COLLECTIONS)} full), {1000 * sum(d for _, d, _ in COLLECTIONS):.0f} ms in all, "
          f"longest {1000 * max((d for _, d, _ in COLLECTIONS), default=0):.0f} ms")
    for a, b in zip(marks, marks[1:]):
        if b - a > 0.12:
            inside = [round(1000 * d) for t, d in FRAMES if a <= t < b and d > 0.01]
            collected = [round(1000 * d) for t, d, _ in COLLECTIONS if a <= t < b and d > 0.005]
            print(f"{'':<14} gap {1000 * (b - a):.0f} ms: frames {inside} ms, collections {collected} ms")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument("--cases", default="20,120,cliff,cartpole:dqn",
                   help="open-maze sizes or scene names, each with :ALGO (default q-learning)")
    args = p.parse_args()
    _watch()
    for case in args.cases.split(","):
        asyncio.run(watch(case, args.seconds))


if __name__ == "__main__":
    main()
