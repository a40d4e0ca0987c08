"""Every bundled preset trained on a fixed seed through ``rlplay train``: its metrics file and JSON
summary, so a refactor can be checked to change no result, byte for byte.

    python benchmarks/preset_metrics.py --out before/     # on the old tree
    python benchmarks/preset_metrics.py --out after/      # on the new one
    python benchmarks/preset_metrics.py --compare before/ after/

Deep presets are cut to --deep-steps env steps (their curves diverge at the first differing
float, so a short run already shows a change); tabular ones run their scene's whole budget.
The summary's wall-clock fields are dropped before comparing; everything else must match.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEEP = ("cartpole", "cartpole-a2c", "cartpole-ppo", "cartpole-reinforce", "cartpole-tutorial", "acrobot")
TIMING = ("wall_seconds", "steps_per_second", "seconds_to_solve", "eval_seconds")


def presets() -> list[str]:
    return sorted(p.stem for p in (ROOT / "scenes").glob("*.toml"))


def run(out: Path, seed: int, deep_steps: int) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for name in presets():
        metrics = out / f"{name}.jsonl"
        cmd = [sys.executable, "-m", "rlplay", "train", name, "--seed", str(seed), "--metrics", str(metrics),
               "--json", "--quiet"]
        if name in DEEP:
            cmd += ["--steps", str(deep_steps)]
        done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        summary = json.loads(done.stdout.strip().splitlines()[-1]) if done.stdout.strip() else {"rc": done.returncode, "stderr": done.stderr}
        summary = {k: v for k, v in summary.items() if k not in TIMING}
        (out / f"{name}.summary.json").write_text(json.dumps(summary, indent=1, sort_keys=True))
        print(f"{name:20} rc {done.returncode}  {digest(metrics)}  {summary.get('episodes')} episodes", flush=True)


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16] if path.exists() else "-"


def compare(a: Path, b: Path) -> int:
    names = sorted({p.name for p in a.iterdir()} | {p.name for p in b.iterdir()})
    differ = []
    for n in names:
        pa, pb = a / n, b / n
        same = pa.exists() and pb.exists() and pa.read_bytes() == pb.read_bytes()
        print(f"{n:36} {'identical' if same else 'DIFFERENT'}  {digest(pa)} {digest(pb)}")
        if not same:
            differ.append(n)
    print(f"{len(names) - len(differ)} of {len(names)} files identical")
    return 1 if differ else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--deep-steps", type=int, default=3000)
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("A", "B"))
    args = ap.parse_args()
    if args.compare:
        return compare(*args.compare)
    if not args.out:
        ap.error("--out or --compare")
    run(args.out, args.seed, args.deep_steps)
    return 0


if __name__ == "__main__":
    sys.exit(main())
