"""The race screen while its runs train flat out, against the same race with no UI at all.

2 contestants (SARSA, Q-learning) × 10 seeds on the cliff with no budget, measured in the same run:
  * steps per second, all runs together: in the app vs the same Race driven headless (ratio);
  * p95 interval between redraws while training (the screen polls at 10 Hz: 100 ms; target <= 150 ms);
  * a key's action: a key event posted to the app until its bound action ran (target <= 50 ms);
  * quitting: `q` during the race until the app has exited and every worker process is gone
    (target <= 500 ms);
  * memory: RSS of the app and of its workers before and after a long race (--long-steps in all).
Prints medians of --repeats. The machine's other load shows in every figure: compare the ratio.

    python benchmarks/race_ui.py [--seconds 4] [--repeats 3] [--seeds 10] [--long-steps 10000000]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from ui_throughput import Driver, percentile, rss_mb  # noqa: E402

from rlplay.core.race.contestants import contestants  # noqa: E402
from rlplay.core.race.runner import Race  # noqa: E402
from rlplay.core.run.session import Session  # noqa: E402
from rlplay.core.sweep.grid import SweepSpec  # noqa: E402
from rlplay.tui.app import RlplayApp  # noqa: E402

PAGE = os.sysconf("SC_PAGE_SIZE")
TICK = os.sysconf("SC_CLK_TCK")


def field(seeds: int):
    spec = SweepSpec.from_scene("cliff", algos=("sarsa", "q-learning"), seeds=tuple(range(seeds)),
                                budget={"episodes": 10**9})
    return contestants(spec)


def rss_of(pids: list[int]) -> float:
    total = 0
    for pid in pids:
        try:
            with open(f"/proc/{pid}/statm") as fh:
                total += int(fh.read().split()[1]) * PAGE
        except OSError:
            pass
    return total / 2**20


def cpu_of(pids: list[int]) -> float:
    """CPU seconds the processes have used (user + system)."""
    total = 0
    for pid in pids:
        try:
            with open(f"/proc/{pid}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
            total += int(fields[11]) + int(fields[12])
        except OSError:
            pass
    return total / TICK


def headless(seeds: int, seconds: float) -> tuple[float, float]:
    """The reference: the same race, no UI; the parent only takes in the updates.
    (steps per second, steps per CPU second of the workers)."""
    race = Race(field(seeds))
    try:
        race.settle()  # every worker up and its sessions built, as in the app
        race.train()
        while race.steps == 0:
            race.poll()
            time.sleep(0.01)
        pids = race.alive()
        start, t0, cpu0 = race.steps, time.perf_counter(), cpu_of(pids)
        while time.perf_counter() - t0 < seconds:
            race.poll()
            time.sleep(0.1)
        race.settle()
        steps = race.steps - start
        return steps / (time.perf_counter() - t0), steps / max(cpu_of(pids) - cpu0, 1e-9)
    finally:
        race.close()


class RaceDriver(Driver):
    def screen(self):
        return self.app.screen  # the race screen, on top of the playground


async def in_app(seeds: int, seconds: float, long_steps: int = 0) -> dict[str, float]:
    first = field(seeds)
    app = RlplayApp(Session(first[0].runs[0].scene()), race=first)
    out: dict[str, float] = {}
    async with app.run_test(size=(120, 36)) as pilot:
        while app.race is None or not hasattr(app.screen, "redraws"):
            await pilot.pause(0.01)
        race, screen = app.race, app.screen
        await asyncio.to_thread(race.settle)
        pids = race.alive()
        out["rss_before_mb"] = rss_mb() + rss_of(pids)
        driver = RaceDriver(app)
        race.train()
        while race.steps == 0:
            await asyncio.sleep(0.01)
        start, t0, cpu0, workers0 = race.steps, time.perf_counter(), time.process_time(), cpu_of(pids)
        screen.redraws.clear()
        await asyncio.sleep(seconds)
        elapsed = time.perf_counter() - t0
        out["ui_cpu_percent"] = 100 * (time.process_time() - cpu0) / elapsed
        out["steps_per_second"] = (race.steps - start) / elapsed
        out["worker_cpu"] = (cpu_of(pids) - workers0) / elapsed
        out["steps_per_cpu_second"] = (race.steps - start) / max(cpu_of(pids) - workers0, 1e-9)
        marks = list(screen.redraws)
        intervals = [b - a for a, b in zip(marks, marks[1:])]
        out["p95_redraw_ms"] = 1000 * percentile(intervals, 0.95)
        out["redraws_per_second"] = len(marks) / elapsed
        latencies = []
        for _ in range(8):
            await asyncio.sleep(0.25)
            latencies.append(await driver.press("s", "s"))  # the seed shown: a real binding that tells the workers
        out["key_ms"] = 1000 * statistics.median(latencies)
        out["key_max_ms"] = 1000 * max(latencies)
        if long_steps:
            peak = 0.0
            t_long = time.perf_counter()
            while race.steps < long_steps:
                await asyncio.sleep(0.5)
                peak = max(peak, rss_mb() + rss_of(pids))
            out["rss_peak_mb"] = peak
            out["rss_end_mb"] = rss_mb() + rss_of(pids)
            out["long_seconds"] = time.perf_counter() - t_long
            out["long_episodes"] = sum(s.episodes for s in race.states)
        quit_t0, acted = time.perf_counter(), screen.last_action_at
        driver.keys.put(("q", "q"))
        while race.alive() or not race.closed:
            await asyncio.sleep(0.001)
        out["quit_ms"] = 1000 * (time.perf_counter() - quit_t0)
        out["quit_after_action_ms"] = 1000 * (time.perf_counter() - screen.last_action_at) if screen.last_action_at != acted else float("nan")
        driver.close()
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=4.0)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--long-steps", type=int, default=10_000_000, help="steps in all for the memory run (0: skip)")
    args = p.parse_args()

    ref, runs = [], []
    for _ in range(args.repeats):
        ref.append(headless(args.seeds, args.seconds))
        runs.append(asyncio.run(in_app(args.seeds, args.seconds)))
    med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    headless_sps = statistics.median(r[0] for r in ref)
    headless_per_cpu = statistics.median(r[1] for r in ref)
    print(f"\nrace: cliff, sarsa vs q-learning × {args.seeds} seeds, {os.cpu_count()} CPUs; medians of "
          f"{args.repeats} runs of {args.seconds:g} s")
    print(f"  headless race (no UI)      {headless_sps:>10,.0f} steps/s")
    print(f"  in the app                 {med['steps_per_second']:>10,.0f} steps/s   ratio {med['steps_per_second'] / headless_sps:.2f}")
    print(f"  steps per worker CPU-second: headless {headless_per_cpu:,.0f}, in the app {med['steps_per_cpu_second']:,.0f}"
          f"   ratio {med['steps_per_cpu_second'] / headless_per_cpu:.2f}; the workers had {med['worker_cpu']:.2f} CPUs"
          " (they run at nice 10: on a loaded machine everything else comes first)")
    print(f"  the app's own CPU          {med['ui_cpu_percent']:>10.0f} % of a core (the UI never trains: drawing and taking in updates)")
    print(f"  redraws                    {med['redraws_per_second']:>10.1f} /s       p95 interval {med['p95_redraw_ms']:.0f} ms (target <= 150 ms)")
    print(f"  key press -> action        {med['key_ms']:>10.1f} ms (median; worst {med['key_max_ms']:.1f} ms; target <= 50 ms)")
    print(f"  q -> no worker left        {med['quit_ms']:>10.1f} ms (target <= 500 ms; from the action: {med['quit_after_action_ms']:.1f} ms)")
    if args.long_steps:
        mem = asyncio.run(in_app(args.seeds, 1.0, args.long_steps))
        print(f"\nmemory, {args.long_steps:,} steps in all in the app ({mem['long_episodes']:,} episodes, {mem['long_seconds']:.0f} s):")
        print(f"  RSS (app + workers) before {mem['rss_before_mb']:.0f} MiB, peak {mem['rss_peak_mb']:.0f} MiB, "
              f"end {mem['rss_end_mb']:.0f} MiB (end / before {mem['rss_end_mb'] / mem['rss_before_mb']:.2f})")


if __name__ == "__main__":
    main()
