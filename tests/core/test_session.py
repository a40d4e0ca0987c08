"""The session engine: deterministic by seed, hand steps are training, stoppable, bounded memory."""

from __future__ import annotations

import dataclasses
import json
import threading
import time

import numpy as np
import pytest

from rlplay.core.run.metrics import EpisodeRecord, ReturnHistory, RunStats
from rlplay.core.run.session import Session
from rlplay.core.run.snapshot import Snapshot
from rlplay.core.world.scenes import load_scene


def _records(scene="cliff", algo="q-learning", seed=0, episodes=150, **params):
    session = Session(load_scene(scene), algo=algo, seed=seed, params=params or None)
    records = []
    session.run(episodes=episodes, on_episode=records.append)
    return session, "\n".join(json.dumps(r.to_json()) for r in records).encode()


@pytest.mark.parametrize("scene,algo", [("cliff", "q-learning"), ("cliff", "sarsa"), ("frozenlake", "expected-sarsa"),
                                        ("frozenlake", "value-iteration"), ("maze", "q-learning")])
def test_same_seed_gives_byte_identical_records(scene, algo):
    first, a = _records(scene, algo, seed=4)
    second, b = _records(scene, algo, seed=4)
    assert a == b and len(a) > 1000
    assert first.agent.state_dict()["q_table"].tobytes() == second.agent.state_dict()["q_table"].tobytes()
    _, c = _records(scene, algo, seed=5)
    assert c != a


def test_records_have_the_metric_fields():
    session, blob = _records(episodes=5)
    rows = [json.loads(line) for line in blob.decode().splitlines()]
    assert list(rows[0]) == ["episode", "return", "length", "epsilon", "steps", "terminated"]
    assert [r["episode"] for r in rows] == [1, 2, 3, 4, 5]
    assert all(r["terminated"] for r in rows)  # the cliff has no time limit
    assert rows[-1]["steps"] == session.total_steps - session.episode_steps
    assert all(b["steps"] - a["steps"] == b["length"] for a, b in zip(rows, rows[1:]))


def test_hand_steps_are_exactly_training():
    n = 3000
    by_hand = Session(load_scene("cliff"), algo="sarsa", seed=2)
    hand_records = [r.episode for r in (by_hand.step() for _ in range(n)) if r.episode is not None]
    run = Session(load_scene("cliff"), algo="sarsa", seed=2)
    run_records = []
    assert run.run(steps=n, on_episode=run_records.append) == n
    assert hand_records == run_records and len(run_records) > 5
    assert by_hand.total_steps == run.total_steps == n
    assert by_hand.agent.q == run.agent.q
    assert by_hand.obs == run.obs and by_hand.episode_steps == run.episode_steps


def test_hand_step_reports_the_transition_and_update():
    session = Session(load_scene("cliff"), algo="q-learning", seed=0)
    result = session.step()
    t = result.transition
    assert t.obs == 36 and 0 <= t.action < 4
    assert result.update.kind == "td" and result.update.q_after == session.agent.q[36][t.action]
    assert session.snapshot.last_step is result and session.snapshot.steps == 1


def test_episode_budget_stops_at_the_episode_end():
    session = Session(load_scene("cliff"), seed=0)
    session.run(episodes=7)
    assert session.stats.episodes == 7 and session.episode_steps == 0
    session.run(episodes=3)
    assert session.stats.episodes == 10


def test_run_stops_when_the_event_is_set():
    session = Session(load_scene("maze"), seed=0)
    stop = threading.Event()
    worker = threading.Thread(target=session.run, args=(stop,), daemon=True)
    worker.start()
    time.sleep(0.2)
    stop.set()
    worker.join(timeout=5)
    assert not worker.is_alive()
    assert session.total_steps > 0


def test_run_checks_a_stop_callable_every_few_steps():
    session = Session(load_scene("cliff"), seed=0)
    taken = session.run(lambda: session.total_steps >= 1000)
    assert 1000 <= taken <= 1064


def test_run_checks_stop_at_every_episode_end():
    # Session.run's docstring: "stop is checked at least every 64 steps and at every episode end".
    session = Session(load_scene("cliff"), seed=0)
    records = []
    session.run(lambda: session.stats.episodes >= 1, on_episode=records.append)
    assert len(records) == 1
    assert session.total_steps == records[0].steps


def test_return_history_stays_bounded_over_a_million_episodes():
    stats = RunStats()
    n = 1_000_000
    for i in range(1, n + 1):
        stats.add(EpisodeRecord(i, -5.0, 5, 0.1, 5 * i, True))
    history = stats.history
    assert len(history.ends) < history.capacity and len(history.means) < history.capacity
    assert len(history.lows) < history.capacity and len(stats.recent) == 100
    ends, means = history.points()
    assert ends[-1] == n and len(ends) <= history.capacity
    assert set(means) == {-5.0}
    assert stats.mean_recent == -5.0 and stats.episodes == n


def test_return_history_means_of_a_ramp_are_right():
    history = ReturnHistory(capacity=64)
    n = 100_003
    for i in range(1, n + 1):
        history.add(i, float(i))
    ends, means = history.points()
    assert len(ends) <= 64 and ends[-1] == n
    starts = (0,) + ends[:-1]
    for lo, hi, mean in zip(starts, ends, means):
        assert mean == pytest.approx((lo + 1 + hi) / 2)  # mean of lo+1 .. hi
    sizes = np.diff((0,) + ends)
    assert float(np.dot(sizes, means) / n) == pytest.approx((n + 1) / 2)
    assert history.lows[0] == 1.0 and history.highs[0] == ends[0]


def test_snapshot_is_immutable_and_does_not_follow_training():
    session = Session(load_scene("cliff"), seed=0)
    session.run(episodes=20)
    snap = session.snapshot
    assert isinstance(snap, Snapshot) and snap.episodes == 20
    with pytest.raises(dataclasses.FrozenInstanceError):
        snap.steps = 0
    table = snap.view.q_table.copy()
    session.run(episodes=20)
    assert np.array_equal(snap.view.q_table, table)
    assert not np.array_equal(session.snapshot.view.q_table, table)
    assert session.snapshot.episodes == 40 and session.snapshot.version > snap.version
    assert isinstance(snap.trail, tuple) and isinstance(snap.hyperparameters, dict)
    # The snapshot's arrays are read-only copies: a reader can neither edit them nor the agent.
    with pytest.raises(ValueError):
        snap.view.q_table[:] = 1e9
    assert max(max(row) for row in session.agent.q) < 1e9


def test_snapshot_observation_arrays_are_read_only():
    from rlplay.core.run.snapshot import frozen

    obs = np.arange(4.0)
    held = frozen(obs)
    assert not held.flags.writeable and np.array_equal(held, obs)
    obs[0] = 9.0
    assert held[0] == 0.0


def test_snapshot_counts_and_history():
    session = Session(load_scene("cliff"), seed=0)
    records = []
    session.run(episodes=30, on_episode=records.append)
    snap = session.snapshot
    assert snap.steps == session.total_steps and snap.last_return == records[-1].ret
    assert snap.mean_return_100 == pytest.approx(np.mean([r.ret for r in records]))
    assert snap.best_return == max(r.ret for r in records)
    assert snap.history[0] == tuple(range(1, 31))
    session.set_hyperparameter("epsilon", 0.05)
    session.publish()
    assert session.snapshot.markers[-1] == (30, "epsilon=0.05") and session.snapshot.epsilon == 0.05


def test_evaluate_does_not_disturb_training():
    plain = Session(load_scene("cliff"), algo="sarsa", seed=3)
    plain.run(episodes=50)
    plain.run(episodes=50)
    checked = Session(load_scene("cliff"), algo="sarsa", seed=3)
    checked.run(episodes=50)
    checked.evaluate(5)
    checked.run(episodes=50)
    assert checked.agent.q == plain.agent.q and checked.total_steps == plain.total_steps


def test_evaluate_is_greedy_and_capped():
    session = Session(load_scene("cliff"), algo="q-learning", seed=0)
    # Untrained: all-zero Q, the greedy action is always "up", never reaching G: capped at 1000 steps.
    assert session.evaluate(2) == [-1000.0, -1000.0]
    lake = Session(load_scene("frozenlake"), algo="q-learning", seed=0)
    assert all(r in (0.0, 1.0) for r in lake.evaluate(20))


def test_kept_names_the_evaluation_whose_state_is_kept():
    from rlplay.core.run.evaluation import EvalPlan, Evaluations

    evals = Evaluations(EvalPlan(every=10))
    evals.add([5.0], 10, 1, {"q": 1})  # the best so far, but keep-best is off: nothing kept
    assert evals.kept is None and evals.best_state is None
    evals.set_plan(dataclasses.replace(evals.plan, keep_best=True), 10)
    evals.add([3.0], 20, 2, {"q": 2})  # the first with keep-best on is kept, though 5 was better
    assert evals.kept.mean == 3.0 and evals.best.mean == 5.0 and evals.best_counters == (2, 20)
    evals.add([3.0], 30, 3, {"q": 3})  # a tie keeps the earlier one
    assert evals.best_state == {"q": 2}
    evals.add([7.0], 40, 4, {"q": 4})
    assert evals.kept is evals.best and evals.best_state == {"q": 4} and evals.best_counters == (4, 40)
    evals.set_plan(dataclasses.replace(evals.plan, keep_best=False), 40)
    evals.add([9.0], 50, 5, {"q": 5})  # a new best while keep-best is off: the kept state stays the 7's
    assert evals.best.mean == 9.0 and evals.kept.mean == 7.0 and evals.best_state == {"q": 4}


def test_the_snapshot_names_the_kept_evaluation():
    from rlplay.core.world.scenes import parse_scene

    text = load_scene("cliff").text.replace("[train]", "[train]\neval_every = 200\nkeep_best = true")
    session = Session(parse_scene(text, source="test", name="cliff"))
    session.run(steps=1000)
    snap = session.snapshot
    assert snap.kept_eval is not None and snap.kept_eval is snap.best_eval and snap.keeps_best
