"""Every flag two commands share, and what the flags mean: settings, budgets, run and sweep specs.

The commands import from here; nothing here imports a command. Heavy modules are imported inside
the functions, so building the parser (``rlplay --help``) stays instant.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

# The hyperparameters with flags of their own; any other goes through --set NAME=VALUE.
HYPER_FLAGS = ("epsilon", "gamma", "alpha", "lr")


def add_run_flags(p: argparse.ArgumentParser) -> None:
    """One run: --algo, --seed and the settings."""
    p.add_argument("--algo", metavar="NAME", help="algorithm: a name (rlplay algos), FILE.py:Class or module:Class (default: the scene's preset)")
    p.add_argument("--seed", type=int, metavar="N", help="random seed (default: the scene's)")
    add_setting_flags(p)


def add_setting_flags(p: argparse.ArgumentParser, lists: bool = False) -> None:
    """The hyperparameter flags; ``lists``: each takes values separated by commas (a sweep)."""
    x = "X[,X...]" if lists else "X"
    p.add_argument("--epsilon", metavar=x, help="exploration rate ε")
    p.add_argument("--gamma", metavar=x, help="discount factor γ")
    p.add_argument("--alpha", metavar=x, help="step size α (tabular)")
    p.add_argument("--lr", metavar=x, help="learning rate (deep agents)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=V1,V2,..." if lists else "NAME=VALUE",
                   help="any other hyperparameter; repeatable")


def add_budget_flags(p: argparse.ArgumentParser, *, per_run: bool, eval_episodes: str) -> None:
    """How long a run trains and how it is evaluated: the fields of ``RunSpec.BUDGET_FIELDS``.
    ``per_run``: the command trains many runs (a sweep, a race), each with this budget."""
    each = "per run (default: the scene's budget)" if per_run else "to train"
    p.add_argument("--episodes", type=int, metavar="N", help=f"episodes {each}")
    p.add_argument("--steps", type=int, metavar="N", help=f"env steps {each}")
    p.add_argument("--eval-episodes", type=int, metavar="N", help=eval_episodes)
    p.add_argument("--eval-every", type=int, metavar="N", help="evaluate the greedy policy every N env steps while training (default: the scene's; 0: never)")
    p.add_argument("--checkpoint-episodes", type=int, metavar="N", help="greedy episodes per evaluation while training (default: the scene's)")
    p.add_argument("--stop-on-solved", action=argparse.BooleanOptionalAction, default=None, help="stop at the first evaluation that reaches the scene's solved level")
    p.add_argument("--keep-best", action=argparse.BooleanOptionalAction, default=None, help="end with (and save) the state of the best evaluation")


def settings(args: argparse.Namespace) -> tuple[tuple[str, str, Any], ...]:
    """Hyperparameter values from flags: (name, flag as typed, value as typed); a later flag wins."""
    from rlplay.core.params import parse_assignment

    out: dict[str, tuple[str, Any]] = {}
    for name in HYPER_FLAGS:
        value = getattr(args, name, None)
        if value is not None:
            out[name] = (f"--{name}", value)
    for item in args.set:
        name, value = parse_assignment(item, where=f"--set {item}", example="--set epsilon_decay=0.99")
        out[name] = (f"--set {item.partition('=')[0].strip()}", value)
    return tuple((name, flag, value) for name, (flag, value) in out.items())


def budget(args: argparse.Namespace) -> dict[str, Any]:
    from rlplay.core.run.training import BUDGET_FIELDS

    return {name: getattr(args, name, None) for name in BUDGET_FIELDS}


def run_spec(scene_ref: str, args: argparse.Namespace):
    """The run the flags ask for (not yet checked)."""
    from rlplay.core.run.training import RunSpec

    return RunSpec.from_scene(scene_ref, algo=args.algo, settings=settings(args), seed=args.seed, **budget(args))


def sweep_spec(args: argparse.Namespace):
    """The sweep (or race) the flags ask for (not yet checked)."""
    from rlplay.core.sweep.grid import SweepSpec, parse_list, parse_seeds

    sets = tuple((name, flag, parse_list(flag, value)) for name, flag, value in settings(args))
    return SweepSpec.from_scene(args.scene, algos=parse_list("--algo", args.algo) if args.algo else (),
                                sets=sets, seeds=parse_seeds(args.seeds), budget=budget(args))


def make_session(scene_ref: str, args: argparse.Namespace, *, announce: bool = False):
    """Load and validate a scene and build a session with the flags applied; RlplayError on bad input."""
    from rlplay.core import agents

    spec = run_spec(scene_ref, args)
    checked = spec.check()
    if announce and not agents.agent_class(checked[1]).tabular:  # torch takes a second to import: say why
        print(f"Starting torch for {checked[1]}…", file=sys.stderr, flush=True)
    return spec.session(checked)


def add_output_flags(p: argparse.ArgumentParser, *, plot: bool) -> None:
    """Results that leave the terminal: TensorBoard logs and (many runs) a learning-curve figure."""
    p.add_argument("--tensorboard", metavar="DIR", help="log scalars for TensorBoard into DIR, one TensorBoard run per run")
    if plot:
        p.add_argument("--plot", metavar="FILE", help="write the learning curves as a figure (.png, .svg or .pdf), as `rlplay plot` does")


def check_backend(args: argparse.Namespace, workers: int) -> None:
    """--workers, --backend and --ray-address together, before anything starts (Ray imported, its token set)."""
    from rlplay.core.errors import RlplayError

    if workers < 1:
        raise RlplayError(f"--workers: expected a whole number >= 1, got {workers}")
    if args.ray_address and args.backend != "ray":
        raise RlplayError("--ray-address: only with --backend ray")
    if args.backend == "ray":
        from rlplay.core.sweep.ray_backend import import_ray

        import_ray(args.ray_address)
