"""The DQN tutorial's bugs, measured: each switched on alone, the tutorial's three together, against
the fixed preset, on seeds drawn at random (printed) — Spinning Up's silent failure, in numbers.

Every run is ``rlplay train cartpole-tutorial --seed S [--set BUG=true]`` in-process, through
:func:`run_training` (the preset's own evaluations, keep-best, its 100-episode final evaluation of
the state kept), with ``--stop-on-solved`` so runs that solve stop there (``--no-stop``: the whole
budget, as the preset itself trains: a first look at 475 on 20 episodes can be a marginal policy,
so the stop costs a solve now and then, the fixed preset's too). Reported per setting:
runs whose final 100-episode greedy mean reaches 475 (the solve rate), the median best greedy
checkpoint mean, the median final mean and the median env steps to the first solve.

    python benchmarks/tutorial_bugs.py --random-seeds 20 --workers 2 --out bugs.jsonl
    python benchmarks/tutorial_bugs.py --seeds 11 12 --only fixed bug_replay_of_one

With ``--out``, each finished run is a line of that file and the seeds are its first line: run the
same command again after a stop and it goes on from there (140 runs are hours on two cores).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import random
import statistics
import sys
import time

PRESET = "cartpole-tutorial"
TUTORIAL = ("bug_truncation_ends", "bug_target_every_100_episodes", "bug_epsilon_per_gradient_step")
CLASSICS = ("bug_no_target_network", "bug_replay_of_one")
SETTINGS = {"fixed": (), **{name: (name,) for name in TUTORIAL + CLASSICS}, "tutorial's three": TUTORIAL}


def run_one(job: tuple[str, int, int | None, bool]) -> dict:
    from rlplay.core.run.training import RunSpec, run_training

    setting, seed, steps, stop = job
    bugs = tuple((name, f"--set {name}", "true") for name in SETTINGS[setting])
    spec = RunSpec.from_scene(PRESET, seed=seed, settings=bugs, stop_on_solved=stop, steps=steps)
    t0 = time.perf_counter()
    s = run_training(spec)
    return {"setting": setting, "seed": seed, "solved_at": s["solved_at_steps"], "best": s["best_eval_mean_return"],
            "final": s["eval_mean_return"], "steps": s["steps"], "seconds": time.perf_counter() - t0,
            "ok": s["eval_mean_return"] is not None and s["eval_mean_return"] >= s["solved"]}


def median(values: list) -> float | None:
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def fmt(x: float | None, spec: str) -> str:
    return "—" if x is None else format(x, spec)


def table(rows: list[dict], settings: list[str]) -> None:
    print(f"\n{'setting':<32} {'solved':>7} {'rate':>5}  {'median best':>11}  {'median final':>12}  {'median solved_at':>16}  failing seeds")
    for setting in settings:
        mine = [r for r in rows if r["setting"] == setting]
        if not mine:
            continue
        ok = sum(r["ok"] for r in mine)
        failing = " ".join(str(r["seed"]) for r in mine if not r["ok"]) or "—"
        print(f"{setting:<32} {ok:>3}/{len(mine):<3} {ok / len(mine):>5.0%}  {fmt(median([r['best'] for r in mine]), '.1f'):>11}"
              f"  {fmt(median([r['final'] for r in mine]), '.1f'):>12}  {fmt(median([r['solved_at'] for r in mine]), ',.0f'):>16}  {failing}")


def read_out(path: str | None) -> tuple[list[dict], list[int] | None]:
    """The runs already in ``path`` and its seeds (None: no such file yet)."""
    if not path or not os.path.exists(path):
        return [], None
    with open(path) as f:
        lines = [json.loads(line) for line in f if line.strip()]
    return [r for r in lines[1:] if "setting" in r], lines[0]["seeds"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", nargs="+", type=int)
    ap.add_argument("--random-seeds", type=int, default=20, metavar="N", help="N seeds drawn at random (printed)")
    ap.add_argument("--only", nargs="+", choices=list(SETTINGS), help="these settings only")
    ap.add_argument("--steps", type=int, help="a budget of env steps other than the preset's")
    ap.add_argument("--no-stop", dest="stop", action="store_false",
                    help="train the whole budget as the preset does (default: stop at the first look at 475)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", metavar="FILE.jsonl", help="keep each run here; run again to go on where it stopped")
    args = ap.parse_args(argv)
    done, kept_seeds = read_out(args.out)
    seeds = kept_seeds or args.seeds or sorted(random.SystemRandom().sample(range(100, 100_000), args.random_seeds))
    settings = args.only or list(SETTINGS)
    print(f"{PRESET}; seeds ({len(seeds)}): {' '.join(map(str, seeds))}", flush=True)
    if args.out and kept_seeds is None:
        with open(args.out, "w") as f:
            f.write(json.dumps({"seeds": seeds}) + "\n")
    rows = [r for r in done if r["setting"] in settings]
    have = {(r["setting"], r["seed"]) for r in rows}
    jobs = [(setting, seed, args.steps, args.stop) for seed in seeds for setting in settings if (setting, seed) not in have]
    if rows:
        print(f"{len(rows)} runs already in {args.out}; {len(jobs)} to go", flush=True)
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(args.workers, maxtasksperchild=1) as pool:
        for r in pool.imap_unordered(run_one, jobs):
            rows.append(r)
            if args.out:
                with open(args.out, "a") as f:  # one line per run: a stop loses only the runs under way
                    f.write(json.dumps(r) + "\n")
            print(f"{r['setting']:<32} seed {r['seed']:>6}  solved_at {fmt(r['solved_at'], ',d'):>7}  best {fmt(r['best'], '.1f'):>6}"
                  f"  final {fmt(r['final'], '.1f'):>6}  {'ok' if r['ok'] else 'FAILS'}  {r['steps']:,} steps in {r['seconds']:.0f} s", flush=True)
    table(rows, settings)
    print(f"\n{len(jobs)} runs in {time.perf_counter() - t0:.0f} s with {args.workers} worker(s), {len(rows)} in the table")
    return 0


if __name__ == "__main__":
    sys.exit(main())
