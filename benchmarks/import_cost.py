"""What every `rlplay` command pays before it starts: `rlplay --help` and `import rlplay`, against
a bare `python -c pass`, and optionally against another tree (--before DIR, e.g. an older
`git archive` of the project: it goes first on PYTHONPATH), interleaved in one run.

Prints the median (and min, max) wall seconds over --repeats runs of each, whether `import rlplay`
imported numpy or gymnasium, and the biggest cumulative `-X importtime` entries of `rlplay --help`.

    python benchmarks/import_cost.py [--repeats 15] [--before /tmp/rlplay-before]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = str(Path(__file__).resolve().parent.parent)  # `python -c` puts the folder it runs in first on sys.path
HELP = "import sys; sys.argv = ['rlplay', '--help']; from rlplay.cli import main; main()"
HEAVY = "import sys, rlplay; print(sorted(m for m in ('numpy', 'gymnasium') if m in sys.modules))"


def timed(code: str, env: dict[str, str]) -> float:
    began = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], env=env, cwd=env.get("PYTHONPATH", ROOT),
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    return time.perf_counter() - began


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--before", metavar="DIR", help="another tree of rlplay, measured interleaved")
    args = parser.parse_args()
    here = dict(os.environ)
    trees = {"this tree": here}
    if args.before:
        trees["before"] = {**here, "PYTHONPATH": args.before}
    cases = [("python -c pass", "pass", here)] + [
        (f"{what} ({tree})", code, env) for tree, env in trees.items()
        for what, code in (("rlplay --help", HELP), ("import rlplay", "import rlplay"))]
    seconds: dict[str, list[float]] = {name: [] for name, _, _ in cases}
    for _ in range(args.repeats):  # interleaved: the machine's load falls on every case alike
        for name, code, env in cases:
            seconds[name].append(timed(code, env))
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; {args.repeats} runs each, interleaved")
    for name, xs in seconds.items():
        print(f"{name:32} median {statistics.median(xs):.3f} s  (min {min(xs):.3f}, max {max(xs):.3f})")
    for tree, env in trees.items():
        heavy = subprocess.run([sys.executable, "-c", HEAVY], env=env, cwd=env.get("PYTHONPATH", ROOT),
                               capture_output=True, text=True).stdout.strip()
        print(f"import rlplay ({tree}) imports: {heavy}")
    profile = subprocess.run([sys.executable, "-X", "importtime", "-c", HELP], env=here, cwd=ROOT,
                             capture_output=True, text=True).stderr
    rows = [line.split("|") for line in profile.splitlines() if line.startswith("import time:") and "cumulative" not in line]
    top = sorted(rows, key=lambda r: -int(r[1]))[:8]
    print("rlplay --help, -X importtime, biggest cumulative (µs):")
    for row in top:
        print(f"  {int(row[1]):>8}  {row[2].rstrip()}")


if __name__ == "__main__":
    main()
