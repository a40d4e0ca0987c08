"""The parsers of the commands whose results leave the terminal: ``plot``, ``record`` and ``tune``.

Only argparse here (``rlplay --help`` stays instant); each command's module runs it.
"""

from __future__ import annotations

import argparse

from rlplay.cli.flags import add_budget_flags, add_setting_flags


def add_result_commands(sub: argparse._SubParsersAction) -> None:
    plot = sub.add_parser("plot", help="draw learning curves from sweeps or metrics files into a figure", description=(
        "Learning curves for a report: the IQM over seeds with its 95%% bootstrap interval (the sweep "
        "table's statistics), greedy evaluations as points, the optimum and solved lines. RUNS are sweep "
        "folders (a curve per configuration), folders of metrics files (race --metrics) or metrics files."))
    plot.add_argument("runs", nargs="+", metavar="RUNS", help="sweep folders, folders of metrics files, or metrics files")
    plot.add_argument("--out", required=True, metavar="FILE", help="the figure: .png, .svg or .pdf")
    plot.add_argument("--x", choices=("steps", "episodes"), default="steps", help="the x axis (default: steps)")
    plot.add_argument("--smooth", type=int, default=1, metavar="N", help="a moving mean over N episodes first (default: 1, none)")
    plot.add_argument("--scene", metavar="SCENE", help="draw this scene's optimum and solved lines (a sweep folder knows its own)")
    plot.add_argument("--title", help="the figure's title")

    record = sub.add_parser("record", help="record a saved agent's greedy episodes as a cast or a GIF", description=(
        "Play a saved agent's greedy episodes, drawn as the playground draws the world, into an "
        "asciinema v2 cast (.cast: `asciinema play FILE`) or an animated GIF (.gif)."))
    record.add_argument("scene", nargs="?", default=None, help="bundled scene name or a .toml file (default: the agent's own)")
    record.add_argument("--load", required=True, metavar="AGENT", help="a file written by `rlplay train --save` or the playground")
    record.add_argument("--episodes", type=int, default=1, metavar="N", help="episodes to record (default: 1)")
    record.add_argument("--seed", type=int, metavar="N", help="the first episode's seed (default: the evaluation seeds)")
    record.add_argument("--out", required=True, metavar="FILE", help="FILE.cast or FILE.gif")
    record.add_argument("--fps", type=float, default=20.0, metavar="N", help="frames a second (default: 20)")
    record.add_argument("--size", default="80x24", metavar="COLSxROWS", help="the terminal drawn (default: 80x24)")

    tune = sub.add_parser("tune", help="find settings with Optuna: each trial trained on several seeds", description=(
        "An Optuna study over a scene's settings: each trial is K seeds of `rlplay train` with the trial's "
        "settings, scored by the IQM of their final greedy evaluations. The study lives in DIR "
        "(a journal file), so --resume continues it; at the end DIR/best.toml is the scene with the best settings."))
    tune.add_argument("scene", help="bundled scene name or a .toml file")
    tune.add_argument("--algo", metavar="NAME", help="algorithm (default: the scene's preset)")
    tune.add_argument("--trials", type=int, default=20, metavar="N", help="trials to run (default: 20); with --resume, more")
    tune.add_argument("--seeds", type=int, default=3, metavar="K", help="training seeds per trial, 0 to K-1 (default: 3)")
    tune.add_argument("--param", action="append", default=[], metavar="NAME=LOW:HIGH[:log]|A,B,C",
                      help="a setting to search; repeatable (default: the algorithm's main settings, from their ranges)")
    add_setting_flags(tune)
    add_budget_flags(tune, per_run=True, eval_episodes="greedy evaluation episodes after each run: its score (default: the scene's)")
    tune.add_argument("--objective", choices=("final", "online"), default="final",
                      help="final: the greedy evaluations after training; online: the last 100 training episodes")
    tune.add_argument("--sampler", choices=("tpe", "random"), default="tpe", help="Optuna's sampler (default: tpe)")
    tune.add_argument("--pruner", choices=("median", "none"), default="median",
                      help="stop trials whose evaluations while training fall below the median (default: median)")
    tune.add_argument("--study-seed", type=int, default=0, metavar="N", help="the sampler's seed (default: 0)")
    tune.add_argument("--workers", type=int, metavar="N", help="runs at once (default: the CPU count)")
    tune.add_argument("--backend", choices=("local", "ray"), default="local", help="where runs run (default: local)")
    tune.add_argument("--ray-address", metavar="ADDR", help="an existing Ray cluster, e.g. HOST:6379 (default: start a local Ray)")
    tune.add_argument("--out", required=True, metavar="DIR", help="the study's folder: study.journal, best.toml")
    tune.add_argument("--resume", action="store_true", help="carry on the study in DIR")
    tune.add_argument("--json", action="store_true", help="print the result as JSON as the last line")
    tune.add_argument("--quiet", action="store_true", help="no progress bar or live table")
