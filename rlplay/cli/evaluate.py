"""``rlplay eval``: a saved agent's greedy policy, evaluated on fresh seeds."""

from __future__ import annotations

import argparse


def run(args: argparse.Namespace) -> int:
    import json

    from rlplay.core.run.session import Session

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
        print(f"{session.scene.evaluation} evaluation ({len(returns)} episodes): mean return {mean:.2f}" if returns else "no evaluation episodes")
    return 0
