"""Training in the playground against headless training, in alternating windows of one run.

ui_throughput.py measures the app and headless training one after the other, seconds apart; on a
shared machine whose speed moves by 2x from one minute to the next (its headless spread), the
ratio of two such medians says little. Here one app and one headless session (same scene,
algorithm and seed) take turns: the app trains for a window while headless waits, then the app
pauses and the headless session trains for a window, and so on. Each pair's ratio compares two
windows a second apart, at about the same point of training; the table gives their median and
quartiles. The app runs as a person runs it: its worker trains, the UI process draws (120 x 36).

Also, while the app trains flat out: key -> screen, from a key posted (by a thread standing in for
the terminal's input, as in ui_throughput.py) until the first frame painted after its action ran
(a key that changes what is drawn: ``v``, values on and off, on a grid; ``i``, the internals
panel, on CartPole). Flat out, DQN's rounds of 128 gradient steps take the UI's snapshots away for
their length, not the UI's keys: the UI process draws on its own.

    python benchmarks/ui_paired.py [--pairs 10] [--window 1.0] [--sizes 20,60,120] [--cliff] [--dqn]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from textual.screen import Screen  # noqa: E402
from ui_throughput import Driver, percentile, steps_of  # noqa: E402

from rlplay.core.run.session import Session  # noqa: E402
from rlplay.core.world.mazes import open_maze_scene  # noqa: E402
from rlplay.core.world.scenes import Scene, load_scene  # noqa: E402
from rlplay.tui.app import RlplayApp  # noqa: E402

PAINTS: list[float] = []  # when each frame was painted (the compositor's refresh ended)


def _count_paints() -> None:
    refresh = Screen._compositor_refresh

    def counted(self: Screen) -> None:
        try:
            refresh(self)
        finally:
            PAINTS.append(time.perf_counter())

    Screen._compositor_refresh = counted  # type: ignore[method-assign]


async def _until(condition, timeout: float = 10.0) -> None:
    deadline = time.perf_counter() + timeout
    while not condition():
        if time.perf_counter() > deadline:
            raise TimeoutError
        await asyncio.sleep(0.002)


async def paired(scene: Scene, algo: str, pairs: int, window: float, keys: int, key: str) -> dict[str, list[float]]:
    """``pairs`` (app, headless) windows of ``window`` s, alternating; then ``keys`` times ``key`` -> screen."""
    reference = Session(scene, algo=algo, seed=0)
    app = RlplayApp(Session(scene, algo=algo, seed=0))
    ratios, app_rates, ref_rates, paints = [], [], [], []
    async with app.run_test(size=(120, 36)) as pilot:
        await pilot.pause()
        await app.settle()
        driver = Driver(app)
        for _ in range(pairs):
            app.toggle_training()
            await _until(lambda: app.engine.training and steps_of(app) > 0)
            await asyncio.sleep(0.2)  # the worker flat out: the window starts with a fresh snapshot
            s0, t0 = steps_of(app), time.perf_counter()
            await asyncio.sleep(window)
            s1, t1 = steps_of(app), time.perf_counter()
            app.pause()
            await app.settle()
            app_rates.append((s1 - s0) / (t1 - t0))
            deadline = time.perf_counter() + window
            r0 = time.perf_counter()
            n = await asyncio.to_thread(reference.run, stop=lambda: time.perf_counter() > deadline, publish_hz=0)
            ref_rates.append(n / (time.perf_counter() - r0))
            ratios.append(app_rates[-1] / ref_rates[-1])
        app.toggle_training()
        await asyncio.sleep(0.5)
        for _ in range(keys):
            await asyncio.sleep(0.2)
            screen = app.main
            before, n = screen.last_action_at, len(driver.sent)
            driver.keys.put((key, key))
            await _until(lambda: screen.last_action_at != before and len(driver.sent) > n)
            acted = screen.last_action_at
            await _until(lambda: PAINTS and PAINTS[-1] > acted)
            paints.append(next(p for p in PAINTS if p > acted) - driver.sent[n])
        app.pause()
        driver.close()
        app.exit()
    return {"ratio": ratios, "app": app_rates, "headless": ref_rates, "key_screen": paints}


def quartiles(values: list[float]) -> tuple[float, float, float]:
    return percentile(values, 0.25), statistics.median(values), percentile(values, 0.75)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--pairs", type=int, default=10)
    p.add_argument("--window", type=float, default=1.0, help="seconds of each window")
    p.add_argument("--keys", type=int, default=10, help="key -> screen presses per case")
    p.add_argument("--sizes", default="20,60,120", help="open mazes (15%% walls), q-learning ('' for none)")
    p.add_argument("--cliff", action="store_true", help="also the cliff, q-learning")
    p.add_argument("--dqn", action="store_true", help="also CartPole, DQN")
    args = p.parse_args()
    _count_paints()
    cases = [(f"{n}x{n} maze", open_maze_scene(int(n)), "q-learning", "v") for n in args.sizes.split(",") if n]
    if args.cliff:
        cases.append(("cliff", load_scene("cliff"), "q-learning", "v"))
    if args.dqn:  # trained flat out for as long as it is measured: not stopped at its solve (490)
        cases.append(("cartpole", replace(load_scene("cartpole"), stop_on_solved=False, stop_at=None), "dqn", "i"))
    print(f"load average before: {os.getloadavg()[0]:.2f}; {args.pairs} pairs of {args.window:g} s windows per case")
    print(f"  {'case':<14} {'algo':<10} {'playground/headless: q1  median  q3':>36}  {'headless steps/s (range)':>26}  key->screen p50 / max")
    for name, scene, algo, key in cases:
        r = asyncio.run(paired(scene, algo, args.pairs, args.window, args.keys, key))
        q1, med, q3 = quartiles(r["ratio"])
        keys = r["key_screen"]
        print(f"  {name:<14} {algo:<10} {q1:>22.2f} {med:>7.2f} {q3:>5.2f}  {statistics.median(r['headless']):>12,.0f} "
              f"({min(r['headless']):,.0f}-{max(r['headless']):,.0f})  {1000 * statistics.median(keys):.0f} / {1000 * max(keys):.0f} ms", flush=True)
    print(f"load average after: {os.getloadavg()[0]:.2f}; targets: ratio >= 0.95, key -> screen <= 50 ms")


if __name__ == "__main__":
    main()
