"""The ``rlplay`` command: the playground (default), the editor, serve, race, and headless train / sweep / eval / scenes / check.

Heavy modules (the engine, rich, Textual, torch) are imported inside the commands, so
``rlplay --help`` stays instant.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

HYPER_FLAGS = ("epsilon", "gamma", "alpha", "lr")


def _add_hyper_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--algo", metavar="NAME", help="algorithm (default: the scene's preset)")
    p.add_argument("--seed", type=int, metavar="N", help="random seed (default: the scene's)")
    _add_setting_flags(p)


def _add_setting_flags(p: argparse.ArgumentParser, lists: bool = False) -> None:
    """The hyperparameter flags; ``lists``: each takes values separated by commas (a sweep)."""
    x = "X[,X...]" if lists else "X"
    p.add_argument("--epsilon", metavar=x, help="exploration rate ε")
    p.add_argument("--gamma", metavar=x, help="discount factor γ")
    p.add_argument("--alpha", metavar=x, help="step size α (tabular)")
    p.add_argument("--lr", metavar=x, help="learning rate (deep agents)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=V1,V2,..." if lists else "NAME=VALUE",
                   help="any other hyperparameter; repeatable")


def _add_eval_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--eval-every", type=int, metavar="N", help="evaluate the greedy policy every N env steps while training (default: the scene's; 0: never)")
    p.add_argument("--checkpoint-episodes", type=int, metavar="N", help="greedy episodes per evaluation while training (default: the scene's)")
    p.add_argument("--stop-on-solved", action=argparse.BooleanOptionalAction, default=None, help="stop at the first evaluation that reaches the scene's solved level")
    p.add_argument("--keep-best", action=argparse.BooleanOptionalAction, default=None, help="end with (and save) the state of the best evaluation")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rlplay", description="A reinforcement-learning playground in the terminal.",
        epilog="Run `rlplay` alone to open the playground on the default scene.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    play = sub.add_parser("play", help="open the playground (the default command)")
    play.add_argument("scene", nargs="?", default=None, help="bundled scene name or a .toml file (default: gridworld)")
    play.add_argument("--load", metavar="FILE", help="open a saved agent (with --algo policy-evaluation: evaluate its greedy policy)")
    _add_hyper_flags(play)

    train = sub.add_parser("train", help="train headless and report", description=(
        "Train headless. Stops at whichever of --episodes/--steps comes first; with neither, "
        "the scene's budget. Then evaluates the greedy policy."))
    train.add_argument("scene", help="bundled scene name or a .toml file")
    train.add_argument("--episodes", type=int, metavar="N", help="episodes to train")
    train.add_argument("--steps", type=int, metavar="N", help="env steps to train")
    _add_hyper_flags(train)
    train.add_argument("--eval-episodes", type=int, metavar="N", help="greedy evaluation episodes afterwards, on fresh seeds (default: the scene's, usually 10; 0 skips)")
    _add_eval_flags(train)
    train.add_argument("--metrics", metavar="FILE.jsonl", help="write one JSON object per episode")
    train.add_argument("--save", metavar="FILE", help="save the trained agent")
    train.add_argument("--json", action="store_true", help="print a JSON summary as the last line")
    train.add_argument("--quiet", action="store_true", help="no progress bar")

    sweep = sub.add_parser("sweep", help="train many seeds and settings at once and compare them", description=(
        "Train every combination of --algo, each setting's list of values and --seeds, each run "
        "exactly as `rlplay train` would, on every core or a Ray cluster; then a table and a "
        "learning-curve chart per configuration."))
    sweep.add_argument("scene", help="bundled scene name or a .toml file")
    sweep.add_argument("--algo", metavar="A[,B...]", help="algorithms (default: the scene's preset)")
    sweep.add_argument("--seeds", default="0-9", metavar="0-19|3,5,8", help="seeds: a range, a list or both (default: 0-9)")
    _add_setting_flags(sweep, lists=True)
    sweep.add_argument("--episodes", type=int, metavar="N", help="episodes per run")
    sweep.add_argument("--steps", type=int, metavar="N", help="env steps per run")
    sweep.add_argument("--eval-episodes", type=int, metavar="N", help="greedy evaluation episodes after each run: its score (default: the scene's)")
    _add_eval_flags(sweep)
    sweep.add_argument("--workers", type=int, metavar="N", help="runs at once: local processes, or the CPUs of a local Ray (default: the CPU count)")
    sweep.add_argument("--backend", choices=("local", "ray"), default="local", help="where runs run (default: local)")
    sweep.add_argument("--ray-address", metavar="ADDR", help="an existing Ray cluster, e.g. HOST:6379 (default: start a local Ray)")
    sweep.add_argument("--out", required=True, metavar="DIR", help="the sweep's folder: runs.jsonl, metrics/, summary.csv")
    sweep.add_argument("--resume", action="store_true", help="carry on the sweep in DIR, skipping the runs it has")
    sweep.add_argument("--json", action="store_true", help="print the summary as JSON instead of the table and chart")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")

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
    _add_setting_flags(race, lists=True)
    race.add_argument("--episodes", type=int, metavar="N", help="episodes per run (default: the scene's budget)")
    race.add_argument("--steps", type=int, metavar="N", help="env steps per run")
    race.add_argument("--eval-episodes", type=int, metavar="N", help="greedy evaluation episodes when a run ends (default: the scene's)")
    _add_eval_flags(race)
    race.add_argument("--workers", type=int, metavar="N", help="worker processes (default: the CPU count)")
    race.add_argument("--metrics", metavar="DIR", help="write each run's metrics, as `rlplay train --metrics` does, into DIR")
    race.add_argument("--headless", action="store_true", help="no playground: train every run to its budget, print the table")
    race.add_argument("--json", action="store_true", help="with --headless: print the table as JSON")
    race.add_argument("--quiet", action="store_true", help="with --headless: no progress bar")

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
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from rlplay.core.errors import RlplayError

    command = args.command or "play"
    try:
        if command == "play" and args.command is None:
            args = build_parser().parse_args(["play", *(argv if argv is not None else sys.argv[1:])])
        return COMMANDS[command](args)
    except RlplayError as exc:
        print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `rlplay ... | head`: the reader left; no traceback about it
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


# --- shared -------------------------------------------------------------------------------
def _settings(args: argparse.Namespace) -> tuple[tuple[str, str, Any], ...]:
    """Hyperparameter values from flags: (name, flag as typed, value as typed); a later flag wins."""
    from rlplay.core.errors import RlplayError

    out: dict[str, tuple[str, Any]] = {}
    for name in HYPER_FLAGS:
        value = getattr(args, name, None)
        if value is not None:
            out[name] = (f"--{name}", value)
    for item in args.set:
        name, eq, value = item.partition("=")
        if not eq or not name.strip():
            raise RlplayError(f"--set {item}: expected NAME=VALUE, e.g. --set epsilon_decay=0.99")
        out[name.strip().replace("-", "_")] = (f"--set {name.strip()}", value)
    return tuple((name, flag, value) for name, (flag, value) in out.items())


def run_spec(scene_ref: str, args: argparse.Namespace):
    """The run the flags ask for (not yet checked)."""
    from rlplay.core.training import RunSpec

    train_flags = ("episodes", "steps", "eval_episodes", "eval_every", "checkpoint_episodes", "stop_on_solved", "keep_best")
    return RunSpec.from_scene(scene_ref, algo=args.algo, settings=_settings(args), seed=args.seed,
                              **{name: getattr(args, name, None) for name in train_flags})


def make_session(scene_ref: str, args: argparse.Namespace, *, announce: bool = False):
    """Load and validate a scene and build a session with the flags applied; RlplayError on bad input."""
    from rlplay.core import agents

    spec = run_spec(scene_ref, args)
    checked = spec.check()
    if announce and not agents.agent_class(checked[1]).tabular:  # torch takes a second to import: say why
        print(f"Starting torch for {checked[1]}…", file=sys.stderr, flush=True)
    return spec.session(checked)


# --- commands -----------------------------------------------------------------------------
def cmd_play(args: argparse.Namespace) -> int:
    from rlplay.core.paths import served_root
    from rlplay.core.session import Session

    if served_root() is not None:
        _end_with_server()

    if args.load:
        session = Session.load(args.load, algo=args.algo)
    else:
        session = make_session(args.scene or "gridworld", args, announce=True)
    from rlplay.tui.app import RlplayApp

    RlplayApp(session).run()
    return 0


def _end_with_server() -> None:
    """A browser tab's process: Linux sends it SIGTERM (a clean quit) when the server dies, even by SIGKILL."""
    import ctypes
    import signal

    try:
        ctypes.CDLL(None).prctl(1, signal.SIGTERM)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass  # no prctl (not Linux): the tab ends when the server asks it to, as it does anyway


def cmd_edit(args: argparse.Namespace) -> int:
    from rlplay.core.scene_edit import SceneDraft

    draft = SceneDraft.open(args.scene)
    from rlplay.tui.app import editor_app

    editor_app(draft).run()
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    from rlplay.cli_train import train

    spec = run_spec(args.scene, args)
    return train(args, spec, spec.session())


def cmd_sweep(args: argparse.Namespace) -> int:
    from rlplay.cli_sweep import sweep

    return sweep(args)


def cmd_serve(args: argparse.Namespace) -> int:
    from rlplay.core.errors import RlplayError

    try:
        from rlplay.cli_serve import serve
    except ImportError as exc:
        raise RlplayError(f"rlplay serve needs textual-serve ({exc.name} is missing): pip install 'rlplay[serve]'") from None
    return serve(args)


def cmd_race(args: argparse.Namespace) -> int:
    from rlplay.cli_race import race

    return race(args)


def cmd_eval(args: argparse.Namespace) -> int:
    import json

    from rlplay.core.session import Session

    session = Session.load(args.file)
    n = session.scene.eval_episodes if args.episodes is None else args.episodes
    returns = session.evaluate(n, seed=args.seed)
    mean = sum(returns) / len(returns) if returns else None
    summary = {"file": args.file, "scene": session.scene.name, "algo": session.algo,
               "eval_episodes": len(returns), "eval_mean_return": mean,
               "eval_returns": returns, "hyperparameters": session.hyperparameters()}
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"{session.scene.name} · {session.algo} · trained {session.stats.episodes:,} episodes, {session.total_steps:,} steps")
        print(f"greedy evaluation ({len(returns)} episodes): mean return {mean:.2f}" if returns else "no evaluation episodes")
    return 0


def cmd_scenes(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from rlplay.core.scenes import GridSpec, bundled_names, load_scene

    table = Table(box=None, header_style="bold")
    for col in ("name", "title", "env", "algorithm"):
        table.add_column(col)
    for name in bundled_names():
        s = load_scene(name)
        env = f"grid {s.env.shape[0]}×{s.env.shape[1]}" if isinstance(s.env, GridSpec) else s.env.id
        table.add_row(name, s.title, env, s.algo)
    Console().print(table)
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    from rlplay.core.errors import RlplayError
    from rlplay.core.scenes import load_scene

    bad = 0
    for ref in args.scenes:
        try:
            scene = load_scene(ref)
        except RlplayError as exc:
            print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
            bad += 1
        else:
            print(f"ok: {scene.source} ({scene.title})")
    return 2 if bad else 0


COMMANDS = {"play": cmd_play, "edit": cmd_edit, "train": cmd_train, "sweep": cmd_sweep, "serve": cmd_serve,
            "race": cmd_race, "eval": cmd_eval, "scenes": cmd_scenes, "check": cmd_check}
