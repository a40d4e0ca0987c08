"""The textbook's figures rlplay must reproduce, on seeds drawn at random (printed), each beside
the book's numbers and a reference computed in the same run. One module per chapter under
``benchmarks/book/`` (see its ``__init__``); ``--only`` picks figures by name, ``--list`` names them.

    python benchmarks/book_figures.py [--seeds 30] [--only dyna,lambda,blackjack] [--list]
"""

from __future__ import annotations

import argparse
import importlib
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

# Chapter modules, in the book's order; each adds its figures to --only.
MODULES = (
    "book.ch02_bandits",
    "book.ch03_gridworld",
    "book.ch04_car_rental",
    "book.ch04_gambler",
    "book.ch05_blackjack",
    "book.ch06_random_walk",
    "book.ch06_max_bias",
    "book.ch07_n_step",
    "book.ch08_dyna",
    "book.ch09_random_walk",
    "book.ch09_n_step",
    "book.ch10_mountain_car",
    "book.ch12_traces",
    "book.ch13_short_corridor",
)
DEFAULT = "dyna,lambda,blackjack"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--only", default=DEFAULT, help=f"figures by name, with commas (default {DEFAULT}); all: every one")
    parser.add_argument("--list", action="store_true", help="name every figure and exit")
    modules = [importlib.import_module(name) for name in MODULES]
    figures = {}
    for module in modules:
        if hasattr(module, "options"):
            module.options(parser)
        # A chapter with one run(seeds) and defaults of its own (9, 10, 13): one figure named chNN,
        # on its first few seeds (run the chapter's file for its options).
        figures.update(getattr(module, "FIGURES", None)
                       or {module.__name__[5:9]: lambda seeds, args, run=module.run, n=module.SEEDS: run(seeds[:n])})
    args = parser.parse_args()
    if args.list:
        print(" ".join(figures))
        return
    wanted = list(figures) if args.only == "all" else args.only.split(",")
    unknown = [name for name in wanted if name not in figures]
    if unknown:
        parser.error(f"--only: unknown figure {', '.join(unknown)}; expected some of {', '.join(figures)}")
    seeds = random.SystemRandom().sample(range(100_000), args.seeds)
    print(f"seeds: {','.join(map(str, seeds))}")
    for name in wanted:
        figures[name](seeds, args)


if __name__ == "__main__":
    main()
