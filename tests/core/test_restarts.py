"""A stalled run restarts from fresh weights (DQN's restart_after), and an evaluation stops once decided
(a scene's train.max_return): events in the metrics, deterministic by seed, off by default."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rlplay.core.agents.dqn import DQNConfig
from rlplay.core.params import recorded
from rlplay.core.run.evaluation import EvalPlan, EvalRecord, Evaluations
from rlplay.core.run.restarts import stalled
from rlplay.core.run.training import RunSpec, run_training
from rlplay.core.world.scenes import load_scene

# A small, quick DQN on CartPole: evaluations every 300 steps, three greedy episodes each.
QUICK = (("learning_starts", "--learning-starts", 100), ("exploration_steps", "--exploration-steps", 500),
         ("train_freq", "--train-freq", 32), ("gradient_steps", "--gradient-steps", 4),
         ("hidden_units", "--hidden-units", 16))


def record(index: int, mean: float) -> EvalRecord:
    return EvalRecord(index, index * 100, index, mean, mean, mean, 10, False)


def test_stalled_counts_evaluations_since_the_attempts_best():
    means = [10.0, 50.0, 40.0, 50.0, 30.0]  # best 50 at the 2nd; the 4th only ties it
    records = [record(i + 1, m) for i, m in enumerate(means)]
    assert stalled(records, 3) and not stalled(records, 4)
    assert not stalled(records[:3], 3)  # too few evaluations to tell
    assert not stalled(records + [record(6, 51.0)], 3)  # a new best ends the stall


def test_restart_after_is_off_by_default_and_left_out_of_the_record_while_off():
    assert DQNConfig().restart_after == 0 and "restart_after" not in recorded(DQNConfig())
    assert recorded(DQNConfig(restart_after=4))["restart_after"] == 4


def run(tmp_path, name: str, *settings, **budget) -> tuple[dict, list[dict], bytes]:
    spec = RunSpec.from_scene("cartpole", seed=11, steps=3000, eval_every=300, checkpoint_episodes=3, eval_episodes=0,
                              stop_on_solved=False, settings=QUICK + (("restart_after", "--restart-after", 0),) + settings, **budget)
    path = tmp_path / f"{name}.jsonl"
    summary = run_training(spec, metrics=str(path))
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    return summary, lines, path.read_bytes()


def test_a_stalled_run_restarts_from_fresh_weights_and_says_so(tmp_path):
    summary, lines, first = run(tmp_path, "a", ("restart_after", "--restart-after", 2))
    events = [line for line in lines if line.get("event") == "restart"]
    assert events, "ten evaluations of a 3,000-step run with a patience of 2 should stall at least once"
    assert summary["restarts"] == [e["steps"] for e in events]
    evals = {line["eval"]: line for line in lines if "eval" in line}  # an event line has no "eval" key
    for e in events:  # each follows the evaluation that found the stall, two below the attempt's best
        assert lines[lines.index(e) - 1] == evals[e["after_eval"]]
        assert all(evals[i]["mean_return"] <= e["attempt_best_mean_return"] for i in (e["after_eval"] - 1, e["after_eval"]))
    assert summary["hyperparameters"]["restart_after"] == 2
    from rlplay.core.sweep.figure import evaluation_points
    from rlplay.core.sweep.stats import episode_returns

    assert len(evaluation_points([first.decode()], "steps")[0]) == len(evals)  # the plot's readers skip events
    assert len(episode_returns(first.decode(), "steps")[0]) == sum("episode" in line for line in lines)
    _, _, again = run(tmp_path, "b", ("restart_after", "--restart-after", 2))
    assert again == first  # deterministic by seed: the fresh weights come from the run's own stream
    plain, plain_lines, _ = run(tmp_path, "c")
    assert "restarts" not in plain and "restart_after" not in plain["hyperparameters"]
    assert not [line for line in plain_lines if "event" in line]


def test_a_restart_gives_fresh_weights_and_a_marker_on_the_reward_plot():
    spec = RunSpec.from_scene("cartpole", seed=5, eval_every=300, checkpoint_episodes=2, stop_on_solved=False,
                              settings=QUICK + (("restart_after", "--restart-after", 0),))
    session = spec.session()
    session.run(steps=600)
    before = [p.detach().clone() for p in session.agent.q_net.parameters()]
    agent = session.agent
    from rlplay.core.run.restarts import restart_if_stalled

    session.agent.set("restart_after", 1)
    evals = session.evaluations
    for mean in (100.0, 20.0):  # a best, then one below it: stalled with a patience of 1
        evals.records.append(record(len(evals.records) + 1, mean))
    done = restart_if_stalled(session, evals.records[-1])
    assert done is not None and session.agent is agent and agent.steps == 0 and agent.memory.size == 0
    assert any(not np.array_equal(a.numpy(), b.detach().numpy()) for a, b in zip(before, agent.q_net.parameters()))
    assert session.stats.markers[-1] == (session.stats.episodes, "restart")
    assert session.publish().markers[-1][1] == "restart"


def plan(**kw) -> Evaluations:
    return Evaluations(EvalPlan(every=100, episodes=20, solved=475.0, max_return=500.0, **kw))


def test_an_evaluation_is_decided_once_the_rest_cannot_reach_the_level_or_beat_the_kept_best():
    evals = plan()
    assert evals.decided([400.0] * 10)  # at best (4000 + 10 × 500) / 20 = 450 < 475
    assert not evals.decided([450.0] * 10)  # 475: it could still solve
    kept = plan(keep_best=True)
    assert not kept.decided([100.0] * 10)  # nothing kept yet: any evaluation may become the best
    kept.add([300.0] * 20, 100, 1, {"w": 1})
    assert kept.decided([50.0] * 10) and not kept.decided([150.0] * 10)  # ceiling 275 ≤ 300; 325 > 300
    assert Evaluations(EvalPlan(every=100, episodes=20, solved=475.0)).decider is None  # no max_return: plays all
    kept.add([500.0] * 20, 200, 2, {"w": 2})  # solved, and kept at 500: nothing can beat it
    assert kept.decided([500.0] * 10)
    short = kept.add([500.0] * 10, 300, 3, {"w": 3})
    assert not short.solved and kept.kept.steps == 200  # ten episodes at 500 are not a solve, nor kept


@pytest.mark.parametrize("keep_best", [False, True])
def test_with_max_return_a_decided_evaluation_plays_fewer_episodes_and_none_solves_short(tmp_path, keep_best):
    assert load_scene("cartpole").max_return == 500.0
    spec = RunSpec.from_scene("cartpole", seed=3, steps=3000, eval_every=300, checkpoint_episodes=20, eval_episodes=0,
                              keep_best=keep_best, stop_on_solved=False, settings=QUICK)
    path = tmp_path / "m.jsonl"
    run_training(spec, metrics=str(path))
    evals = [json.loads(line) for line in path.read_text().splitlines() if line.startswith('{"eval"')]
    short = [e for e in evals if e["eval_episodes"] < 20]
    # With keep-best too: the preset keeps only an evaluation at 475 or more (keep_from), so a poor
    # one cannot become the best kept and is decided as early.
    assert load_scene("cartpole").keep_from == 475.0
    assert short, "an early, poor DQN's evaluations are decided after the first ten episodes"
    assert all(e["eval_episodes"] % 10 == 0 and not e["solved"] and e["mean_return"] < 475 for e in short)
    assert all(e["solved"] is False or e["eval_episodes"] == 20 for e in evals)
