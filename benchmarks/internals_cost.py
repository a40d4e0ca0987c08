"""What the internals panel costs the training: each deep preset trained with its internals trace
kept and with it off (the reference, same run, same seed: the same arithmetic), interleaved, in CPU
seconds of the training thread (steadier than wall time on a shared machine; the fastest of the
rounds, as other processes only ever add to a run's time); then the cost of
making the Internals a snapshot carries, afresh at each of the playground's 30 snapshots a second
(an upper bound: DQN makes them again only after a traced round, every 32nd gradient step).

    python benchmarks/internals_cost.py                      # every deep preset, 3,000 steps, 3 rounds
    python benchmarks/internals_cost.py --presets cartpole --steps 5000 --rounds 5
    python benchmarks/internals_cost.py --per-update --steps 20000   # every deep preset

The claim it checks: the trace costs at most 1% of the training's speed. At these sizes the
on/off ratio is within the machine's noise; ``--per-update`` times the trace itself inside the
training instead (policy agents: against the update it belongs to too), which is steadier.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

PRESETS = ("cartpole", "cartpole-tutorial", "cartpole-ppo", "cartpole-a2c", "cartpole-reinforce", "acrobot")
SNAPSHOT_HZ = 30


def train_cpu_seconds(preset: str, steps: int, record: bool, seed: int) -> tuple[float, float, int]:
    """(CPU seconds of training, CPU seconds per ``internals()`` call, steps) for one run."""
    from rlplay.core.agents.deep import DeepAgent
    from rlplay.core.run.session import Session
    from rlplay.core.world.scenes import load_scene

    DeepAgent.record_internals = record
    session = Session(load_scene(preset), seed=seed)
    session.set_eval_plan(session.evaluations.plan.__class__())  # no evaluation: training alone
    t0 = time.thread_time()
    session.run(steps=steps, publish_hz=0)
    train = time.thread_time() - t0
    calls = 50
    t0 = time.thread_time()
    for _ in range(calls):
        session.agent._drawn = None  # DQN keeps what it made until the next gradient step: time a fresh one
        session.agent.internals()
    per_call = (time.thread_time() - t0) / calls
    return train, per_call, session.total_steps


def per_update(preset: str, steps: int, seed: int) -> tuple[float | None, float | None, float]:
    """The trace timed in place: (µs of it and ms of the whole update, per update of a policy
    agent; None for DQN, whose trace is per gradient step) and its share of the training's seconds."""
    from rlplay.core.agents.deep import PolicyAgent
    from rlplay.core.agents.dqn import DQN
    from rlplay.core.run.session import Session
    from rlplay.core.world.scenes import load_scene

    session = Session(load_scene(preset), seed=seed)
    agent = session.agent
    spent, updates = [0.0, 0.0], [0]

    def timed(method, slot: int, count: bool = False):
        def run(*args, **kwargs):
            t0 = time.perf_counter()
            out = method(*args, **kwargs)
            spent[slot] += time.perf_counter() - t0
            updates[0] += count
            return out
        return run

    # The instance's own attributes shadow the class's: this agent alone is timed.
    if isinstance(agent, PolicyAgent):
        agent.data_stats, agent.trace_update = timed(agent.data_stats, 0), timed(agent.trace_update, 0, True)
        agent._update = timed(agent._update, 1)
    elif isinstance(agent, DQN):  # a traced gradient step's numbers, and its round's point
        agent._record_step, agent._trace_round = timed(agent._record_step, 0), timed(agent._trace_round, 0)
    else:
        raise SystemExit(f"--per-update: {preset} is not a deep preset")
    session.set_eval_plan(session.evaluations.plan.__class__())
    t0 = time.perf_counter()
    session.run(steps=steps, publish_hz=0)
    share = spent[0] / (time.perf_counter() - t0)
    if not updates[0]:
        return None, None, share
    return spent[0] / updates[0] * 1e6, spent[1] / updates[0] * 1e3, share


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="*", default=list(PRESETS))
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=3, help="runs of each kind, interleaved")
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--per-update", action="store_true", help="time the trace where it runs, as a share of the training")
    args = ap.parse_args(argv)
    if args.per_update:
        print(f"{'preset':<20} {'trace µs':>9} {'update ms':>10} {'of the update':>14} {'of the training':>16}")
        for preset in args.presets:
            runs = [per_update(preset, args.steps, args.seed + k) for k in range(args.rounds)]
            share = statistics.median(r[2] for r in runs)
            if runs[0][0] is None:  # DQN
                print(f"{preset:<20} {'–':>9} {'–':>10} {'–':>14} {share:16.2%}", flush=True)
                continue
            trace, update = (statistics.median(r[i] for r in runs) for i in range(2))
            print(f"{preset:<20} {trace:9.1f} {update:10.2f} {trace / (update * 1e3):14.2%} {share:16.2%}", flush=True)
        return 0
    print(f"{'preset':<20} {'off s':>7} {'on s':>7} {'on/off':>7}  {'internals() ms':>14}  {'at 30 Hz':>9}")
    for preset in args.presets:
        off, on, calls = [], [], []
        for _ in range(args.rounds):
            off.append(train_cpu_seconds(preset, args.steps, False, args.seed)[0])
            seconds, per_call, steps = train_cpu_seconds(preset, args.steps, True, args.seed)
            on.append(seconds)
            calls.append(per_call)
        ratio = min(on) / min(off)
        call = statistics.median(calls)
        # A snapshot's internals, 30 times a second, as a share of a second of training.
        share = call * SNAPSHOT_HZ
        print(f"{preset:<20} {min(off):7.2f} {min(on):7.2f} {ratio:7.3f}×"
              f"  {call * 1e3:14.3f}  {share:9.2%}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
