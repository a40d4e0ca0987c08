"""Does tuning help on seeds nobody tuned on? A study's best.toml against the preset, on fresh seeds.

    python benchmarks/tune_check.py STUDY_DIR [--seeds 20] [--workers 2]

Reads the study's tune.json (scene, algorithm, fixed flags, budget) and best.toml, draws fresh
seeds at random (printed; the study trained on seeds 0..K-1), and trains each of: the scene's
preset for that algorithm, the study's start (the preset with the fixed flags, e.g. a bad --lr)
where it differs, and the tuned scene, on every seed through the same ``run_training`` as
``rlplay train``. Prints each one's scores per seed, median, IQM, spread and solve rate.
"""

from __future__ import annotations

import argparse
import json
import random
import signal
import sys
import time
from pathlib import Path

import numpy as np

from rlplay.core.run.training import BUDGET_FIELDS, RunSpec
from rlplay.core.sweep.local import LocalBackend
from rlplay.core.sweep.stats import iqm
from rlplay.core.tune.study import SCORE_KEYS


def scores(spec: RunSpec, seeds: list[int], backend: LocalBackend, key: str) -> list[float]:
    for seed in seeds:
        backend.submit(spec.with_(seed=seed, labels={"algo": spec.algo or "preset", "seed": seed}))
    got: dict[int, float] = {}
    while len(got) < len(seeds):
        for run, outcome in backend.finished(1.0):
            record = outcome["record"]
            if "error" in record:
                sys.exit(f"seed {run.seed}: {record['error']}")
            got[run.seed] = record[key]
    return [got[s] for s in seeds]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("study")
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed-list", help="these seeds (comma-separated) instead of fresh random ones: to finish a check")
    parser.add_argument("--only", help="only this contender: preset, start or tuned")
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # the finally below then closes the workers
    folder = Path(args.study)
    identity = json.loads((folder / "tune.json").read_text())
    budget = {k: identity["budget"].get(k) for k in BUDGET_FIELDS}
    fixed = tuple((name, f"--set {name}", value) for name, value in identity["settings"].items())
    seeds = ([int(s) for s in args.seed_list.split(",")] if args.seed_list
             else sorted(random.SystemRandom().sample(range(10_000, 1_000_000), args.seeds)))
    print(f"{identity['scene']} · {identity['algo']} · fresh seeds: {' '.join(map(str, seeds))}")
    contenders = {"preset": RunSpec.from_scene(identity["scene"], algo=identity["algo"], **budget)}
    if fixed:
        contenders["start " + " ".join(f"{n}={v}" for n, _, v in fixed)] = contenders["preset"].with_(settings=fixed)
    contenders["tuned (best.toml)"] = RunSpec.from_scene(str(folder / "best.toml"), **budget)
    solved = contenders["preset"].scene().solved
    if args.only:
        contenders = {k: v for k, v in contenders.items() if k.startswith(args.only)}
    backend = LocalBackend(args.workers)
    try:
        rows = []
        for name, spec in contenders.items():
            t0 = time.perf_counter()
            got = scores(spec, seeds, backend, SCORE_KEYS[identity["objective"]])
            rows.append((name, got, time.perf_counter() - t0))
            print(f"{name}: {' '.join(f'{s:.0f}' for s in got)}", flush=True)
    finally:
        backend.close(abort=True)
    print(f"\nscore: {SCORE_KEYS[identity['objective']]}")
    print(f"{'':28} {'median':>8} {'IQM':>8} {'min':>8} {'max':>8} {'solved':>7} {'wall s':>7}")
    for name, got, wall in rows:
        rate = f"{sum(s >= solved for s in got)}/{len(got)}" if solved is not None and identity["objective"] == "final" else "—"
        print(f"{name:28} {np.median(got):8.1f} {iqm(got):8.1f} {min(got):8.1f} {max(got):8.1f} {rate:>7} {wall:7.0f}")
    tuned = json.loads(json.dumps({k: v for k, v in identity.items() if k in ("space", "seeds", "objective")}))
    print(f"study: {tuned}; solved level {solved}")


if __name__ == "__main__":
    main()
