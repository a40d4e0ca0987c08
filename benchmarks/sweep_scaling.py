"""How `rlplay sweep` scales: 1 worker against 2 on a CPU-bound tabular sweep, and what Ray adds per run.

  * scaling: the same sweep (cliff, q-learning, --seeds 0-7, --steps 300000) with the local backend
    on 1 worker and on 2, wall time from starting the pool to its last worker gone.
    Target on a 2-core machine: 2 workers take <= 0.6x the time of 1.
  * Ray overhead: many tiny runs (5 episodes each) on a local Ray with 2 CPUs and on the local
    backend with 2 workers, both already started and warmed up, so only per-run costs are left:
    (wall time x slots / runs) for each, and the difference is what Ray adds to a run.
    Ray's own start (ray.init) is printed apart.

Medians of --repeats, the backends interleaved so machine noise hits both alike. "cores kept busy"
is the workers' CPU time over the wall time: near 2 with 2 workers unless something else on the
machine takes a core, which the load average printed first and last tells.

    python benchmarks/sweep_scaling.py [--seeds 8] [--steps 300000] [--tiny-runs 60] [--repeats 3] [--no-ray]
"""

from __future__ import annotations

import argparse
import logging
import os
import resource
import statistics
import tempfile
import time

from rlplay.core.sweep.grid import SweepSpec
from rlplay.core.sweep.local import LocalBackend
from rlplay.core.sweep.runner import Backend, run_sweep
from rlplay.core.sweep.store import SweepDir


def grid(seeds: int, **budget: int) -> tuple[SweepSpec, list]:
    spec = SweepSpec.from_scene("cliff", algos=("q-learning",), seeds=tuple(range(seeds)),
                                budget={"eval_episodes": 0, **budget})
    return spec, spec.check()


def timed_sweep(backend: Backend, spec: SweepSpec, runs: list) -> float:
    """Seconds to run ``runs`` on ``backend`` into a fresh folder (the backend stays open)."""
    with tempfile.TemporaryDirectory() as folder:
        store = SweepDir(folder + "/out")
        store.open(spec.identity(), resume=False)
        t0 = time.perf_counter()
        result = run_sweep(runs, backend, store)
        elapsed = time.perf_counter() - t0
    assert result.failed == 0 and len(result.recorded) == len(runs)
    return elapsed


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def scaling(seeds: int, steps: int, repeats: int) -> None:
    spec, runs = grid(seeds, steps=steps)
    times: dict[int, list[float]] = {1: [], 2: []}
    busy: dict[int, list[float]] = {1: [], 2: []}  # the workers' CPU seconds per wall second
    for _ in range(repeats):
        for workers in (1, 2):
            cpu0 = _children_cpu()
            t0 = time.perf_counter()  # pool start and shutdown included: what a user waits for
            backend = LocalBackend(workers)
            try:
                timed_sweep(backend, spec, runs)
            finally:
                backend.close()  # joins the workers, so their CPU time is counted
            times[workers].append(time.perf_counter() - t0)
            busy[workers].append((_children_cpu() - cpu0) / times[workers][-1])
    one, two = statistics.median(times[1]), statistics.median(times[2])
    print(f"scaling: cliff q-learning, {seeds} runs of {steps:,} steps, median of {repeats}")
    for workers in (1, 2):
        spread = f"{min(times[workers]):.2f}–{max(times[workers]):.2f}"
        print(f"  {workers} worker{'s' if workers > 1 else ' '}  {statistics.median(times[workers]):7.2f} s   (range {spread})"
              f"   cores kept busy: {statistics.median(busy[workers]):.2f}")
    print(f"  ratio 2 workers / 1 worker: {two / one:.2f}   (target <= 0.6)")


def ray_overhead(tiny_runs: int, repeats: int) -> None:
    import ray

    from rlplay.core.sweep.ray_backend import RayBackend

    spec, runs = grid(tiny_runs, episodes=5)
    t0 = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level=logging.ERROR)
    ray_start = time.perf_counter() - t0
    backends: dict[str, Backend] = {"local, 2 workers": LocalBackend(2), "ray, 2 CPUs": RayBackend(2)}
    per_run: dict[str, list[float]] = {name: [] for name in backends}
    try:
        for backend in backends.values():  # warm-up: worker processes started, rlplay imported in each
            timed_sweep(backend, spec, runs[:8])
        for _ in range(repeats):
            for name, backend in backends.items():
                per_run[name].append(timed_sweep(backend, spec, runs) * backend.slots / len(runs) * 1000)
    finally:
        for backend in backends.values():
            backend.close()
        ray.shutdown()
    print(f"Ray overhead: {tiny_runs} runs of 5 episodes (cliff q-learning), warm backends, median of {repeats}")
    print(f"  ray.init with 2 CPUs: {ray_start:.2f} s (once per sweep)")
    for name, values in per_run.items():
        print(f"  {name:18s} {statistics.median(values):7.1f} ms per run   (range {min(values):.1f}–{max(values):.1f})")
    local, on_ray = (statistics.median(v) for v in per_run.values())
    print(f"  Ray adds {on_ray - local:.1f} ms per run")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=8)
    p.add_argument("--steps", type=int, default=300_000)
    p.add_argument("--tiny-runs", type=int, default=60)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--no-ray", action="store_true", help="skip the Ray overhead measurement")
    args = p.parse_args()
    # Another busy process on a 2-core machine takes a core from the 2-worker run: say how busy it was.
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    scaling(args.seeds, args.steps, args.repeats)
    if not args.no_ray:
        ray_overhead(args.tiny_runs, args.repeats)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
