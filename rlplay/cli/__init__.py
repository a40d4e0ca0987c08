"""The ``rlplay`` command: the parser and the command table.

Each command is a module of this package with a ``run(args)``, imported only when it runs; the
flags two commands share are in ``flags``. Heavy modules (the engine, rich, Textual, torch) are
imported inside the commands, so ``rlplay --help`` stays instant.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from rlplay.cli.flags import add_budget_flags, add_output_flags, add_run_flags, add_setting_flags
from rlplay.cli.parsers import add_result_commands

# command -> its module in this package (each has ``run(args) -> exit status``)
COMMANDS = {"play": "play", "edit": "edit", "train": "train", "sweep": "sweep", "serve": "serve",
            "race": "race", "eval": "evaluate", "scenes": "scenes", "check": "scenes:check",
            "plot": "plot", "record": "record", "tune": "tune"}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rlplay", description="A reinforcement-learning playground in the terminal.",
        epilog="Run `rlplay` alone to open the playground on the default scene.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    play = sub.add_parser("play", help="open the playground (the default command)")
    play.add_argument("scene", nargs="?", default=None, help="bundled scene name or a .toml file (default: gridworld)")
    play.add_argument("--load", metavar="FILE", help="open a saved agent (with --algo policy-evaluation: evaluate its greedy policy)")
    add_run_flags(play)

    train = sub.add_parser("train", help="train headless and report", description=(
        "Train headless. Stops at whichever of --episodes/--steps comes first; with neither, "
        "the scene's budget. Then evaluates the greedy policy."))
    train.add_argument("scene", help="bundled scene name or a .toml file")
    add_budget_flags(train, per_run=False, eval_episodes="greedy evaluation episodes afterwards, on fresh seeds (default: the scene's, usually 10; 0 skips)")
    add_run_flags(train)
    train.add_argument("--metrics", metavar="FILE.jsonl", help="write one JSON object per episode")
    train.add_argument("--save", metavar="FILE", help="save the trained agent")
    train.add_argument("--json", action="store_true", help="print a JSON summary as the last line")
    train.add_argument("--quiet", action="store_true", help="no progress bar")
    add_output_flags(train, plot=False)

    sweep = sub.add_parser("sweep", help="train many seeds and settings at once and compare them", description=(
        "Train every combination of --algo, each setting's list of values and --seeds, each run "
        "exactly as `rlplay train` would, on every core or a Ray cluster; then a table and a "
        "learning-curve chart per configuration."))
    sweep.add_argument("scene", help="bundled scene name or a .toml file")
    sweep.add_argument("--algo", metavar="A[,B...]", help="algorithms (default: the scene's preset)")
    sweep.add_argument("--seeds", default="0-9", metavar="0-19|3,5,8", help="seeds: a range, a list or both (default: 0-9)")
    add_setting_flags(sweep, lists=True)
    add_budget_flags(sweep, per_run=True, eval_episodes="greedy evaluation episodes after each run: its score (default: the scene's)")
    sweep.add_argument("--workers", type=int, metavar="N", help="runs at once: local processes, or the CPUs of a local Ray (default: the CPU count)")
    sweep.add_argument("--backend", choices=("local", "ray"), default="local", help="where runs run (default: local)")
    sweep.add_argument("--ray-address", metavar="ADDR", help="an existing Ray cluster, e.g. HOST:6379 (default: start a local Ray)")
    sweep.add_argument("--out", required=True, metavar="DIR", help="the sweep's folder: runs.jsonl, metrics/, summary.csv")
    sweep.add_argument("--resume", action="store_true", help="carry on the sweep in DIR, skipping the runs it has")
    sweep.add_argument("--json", action="store_true", help="print the summary as JSON instead of the table and chart")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    add_output_flags(sweep, plot=True)

    serve = sub.add_parser("serve", help="serve the playground to a browser: one process per tab", description=(
        "Serve the playground to a browser. Each tab gets its own playground process, running as you, "
        "ended when the tab closes; every path typed in it stays inside --root."))
    serve.add_argument("scene", nargs="?", default=None, help="bundled scene name or a .toml file (default: gridworld)")
    serve.add_argument("--host", default="127.0.0.1", help="address to listen on (default: 127.0.0.1, this machine only)")
    serve.add_argument("--port", type=int, default=8000, help="port (default: 8000)")
    serve.add_argument("--root", default=".", metavar="DIR", help="the folder typed paths must stay inside (default: the current one)")

    race = sub.add_parser("race", help="race algorithms or settings on the same seeds, side by side", description=(
        "Race contestants (--algos × each setting's list of values) on the same seeds: every "
        "contestant × seed is exactly the `rlplay train` run with that seed, trained on every core. "
        "Opens the playground; --headless trains every run to its budget and prints the table."))
    race.add_argument("scene", help="bundled scene name or a .toml file")
    race.add_argument("--algos", "--algo", dest="algo", metavar="A,B[,...]", help="algorithms (default: the scene's preset)")
    race.add_argument("--seeds", default="10", metavar="N|0-9|3,5,8", help="a number of seeds, or the seeds (default: 10)")
    add_setting_flags(race, lists=True)
    add_budget_flags(race, per_run=True, eval_episodes="greedy evaluation episodes when a run ends (default: the scene's)")
    race.add_argument("--workers", type=int, metavar="N", help="worker processes (default: the CPU count)")
    race.add_argument("--metrics", metavar="DIR", help="write each run's metrics, as `rlplay train --metrics` does, into DIR")
    race.add_argument("--headless", action="store_true", help="no playground: train every run to its budget, print the table")
    race.add_argument("--json", action="store_true", help="with --headless: print the table as JSON")
    race.add_argument("--quiet", action="store_true", help="with --headless: no progress bar")
    add_output_flags(race, plot=True)

    ev = sub.add_parser("eval", help="evaluate a saved agent's greedy policy")
    ev.add_argument("file", help="a file written by `rlplay train --save` or the playground")
    ev.add_argument("--episodes", type=int, default=None, metavar="N", help="evaluation episodes (default: the scene's)")
    ev.add_argument("--seed", type=int, metavar="N", help="evaluation seed")
    ev.add_argument("--json", action="store_true", help="print a JSON summary as the last line")

    edit = sub.add_parser("edit", help="draw a grid world and play or save it", description=(
        "The scene editor: a bundled scene (saved as a new file), a scene file, a new .toml file, "
        "or with no argument a new small world."))
    edit.add_argument("scene", nargs="?", default=None, help="bundled scene name or a .toml file (default: a new world)")

    sub.add_parser("scenes", help="list the bundled scenes")
    check = sub.add_parser("check", help="validate scene files")
    check.add_argument("scenes", nargs="+", metavar="SCENE")
    add_result_commands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from rlplay.core.errors import RlplayError

    command = args.command or "play"
    try:
        if command == "play" and args.command is None:
            args = build_parser().parse_args(["play", *(argv if argv is not None else sys.argv[1:])])
        module, _, function = COMMANDS[command].partition(":")
        return getattr(importlib.import_module(f"rlplay.cli.{module}"), function or "run")(args)
    except RlplayError as exc:
        print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `rlplay ... | head`: the reader left; no traceback about it
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
