"""Evaluation while training: metrics lines, determinism, solved, stop-on-solved, keep-best, seeds."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from rlplay.core.errors import RlplayError, SceneError
from rlplay.core.run import session as session_module
from rlplay.core.run.evaluation import CHECKPOINT, FINAL, episode_seed, eval_plan
from rlplay.core.run.session import Session
from rlplay.core.run.training import RunSpec, run_training
from rlplay.core.world.scenes import load_scene, parse_scene


def rlplay(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rlplay", *args], capture_output=True, text=True, timeout=120,
                          stdin=subprocess.DEVNULL)


def lines(path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_evaluation_lines_are_marked_deterministic_and_leave_training_alone(tmp_path):
    runs = {}
    for name, extra in (("a", ["--eval-every", "500"]), ("b", ["--eval-every", "500"]), ("plain", [])):
        path = tmp_path / f"{name}.jsonl"
        done = rlplay("train", "cliff", "--algo", "q-learning", "--episodes", "200", "--seed", "7", "--quiet",
                      "--metrics", str(path), *extra)
        assert done.returncode == 0, done.stderr
        runs[name] = path
    assert runs["a"].read_bytes() == runs["b"].read_bytes()
    rows = lines(runs["a"])
    evals = [r for r in rows if "eval" in r]
    episodes = [r for r in rows if "eval" not in r]
    assert evals and all("episode" not in r for r in evals)
    assert [r["eval"] for r in evals] == list(range(1, len(evals) + 1))
    assert all(r["steps"] % 500 == 0 for r in evals)
    assert {"mean_return", "min_return", "max_return", "eval_episodes", "solved"} <= set(evals[0])
    # Evaluating plays its own env: the episode lines are byte-identical to a run without evaluations.
    plain = runs["plain"].read_text().splitlines()
    assert [line for line in runs["a"].read_text().splitlines() if '"eval"' not in line] == plain
    assert len(episodes) == len(plain) == 200
    # Each evaluation line sits after the episodes that ended before it.
    for i, row in enumerate(rows):
        if "eval" in row and i:
            previous = next(r for r in reversed(rows[:i]) if "episode" in r)
            assert previous["steps"] <= row["steps"]


def test_solved_and_stop_on_solved():
    spec = RunSpec.from_scene("cliff", algo="q-learning", seed=3, episodes=2000, eval_every=500, eval_episodes=5)
    full = run_training(spec)
    assert full["solved"] == -17.0  # the cliff scene's level: SARSA's safe path (Q-learning's -13 is better)
    assert full["solved_at_steps"] is not None and full["solved_at_steps"] % 500 == 0
    assert full["steps"] > full["solved_at_steps"]  # without stop-on-solved, training goes on
    stopped = run_training(spec.with_(stop_on_solved=True))
    assert stopped["solved_at_steps"] == full["solved_at_steps"]  # the same run up to there
    assert stopped["steps"] == stopped["solved_at_steps"] < full["steps"]
    # A deterministic world: the final evaluation on fresh seeds replays the solving greedy path.
    assert stopped["eval_mean_return"] == stopped["best_eval_mean_return"] >= -17.0
    assert stopped["evaluations"] == stopped["steps"] // 500


def test_stop_at_stops_at_its_own_level_not_at_solved(tmp_path):
    spec = dict(algo="q-learning", seed=3, episodes=2000, eval_episodes=5)
    full = run_training(RunSpec.from_scene("cliff", eval_every=500, **spec))
    summaries = {}
    for level in (-17.0, -12.0):  # the cliff's solved level, and one above its optimum (-13): never reached
        text = load_scene("cliff").text.replace("[train]", f"[train]\neval_every = 500\nstop_on_solved = true\nstop_at = {level}")
        path = tmp_path / f"cliff{level}.toml"
        path.write_text(text)
        assert eval_plan(parse_scene(text, str(path), "c")).stop_at == level
        summaries[level] = run_training(RunSpec.from_scene(str(path), **spec))
    assert summaries[-17.0]["steps"] == full["solved_at_steps"] < full["steps"]  # as stop_on_solved alone
    assert summaries[-12.0]["steps"] == full["steps"]  # never reached: the whole budget
    assert summaries[-12.0]["solved_at_steps"] == full["solved_at_steps"]  # solved still means the scene's level
    with pytest.raises(SceneError, match="train.stop_at.*stop_on_solved"):
        parse_scene(load_scene("cliff").text.replace("[train]", "[train]\nstop_at = -13.0"), "x.toml", "x")


def test_keep_from_keeps_only_evaluations_at_its_level_and_cuts_poor_ones_short():
    from rlplay.core.run.evaluation import EvalPlan, Evaluations

    def evals(keep_from):
        return Evaluations(EvalPlan(every=100, episodes=100, solved=475.0, keep_best=True, keep_from=keep_from,
                                    max_return=500.0))

    for keep_from in (None, 475.0):
        e = evals(keep_from)
        e.add([150.0] * 100, 100, 5, {"w": 1})
        # A poor policy's first wave: with no level, it could still beat the poor best kept and plays on.
        assert e.decided([20.0] * 10) is (keep_from is not None)
        assert (e.kept is None) is (keep_from is not None)  # 150 kept only where there is no level
        e.add([480.0] * 100, 200, 9, {"w": 2})
        assert e.kept.mean == 480.0 and e.best_state == {"w": 2}
        e.add([470.0] * 100, 300, 12, {"w": 3})
        assert e.kept.mean == 480.0  # not better: the kept one stays
    with pytest.raises(SceneError, match="train.keep_from.*keep_best"):
        parse_scene(load_scene("cliff").text.replace("[train]", "[train]\nkeep_from = -17.0"), "x.toml", "x")
    text = load_scene("cliff").text.replace("[train]", "[train]\neval_every = 500\nkeep_best = true\nkeep_from = -17.0")
    assert eval_plan(parse_scene(text, "x.toml", "x")).keep_from == -17.0


def _wrecking(budget: int, session: Session):
    """An on_episode hook that wrecks the Q-table as the last episode ends: a worse final state."""
    def hook(record):
        if record.episode == budget:
            rng = np.random.default_rng(0)
            session.agent.q = (rng.random(np.shape(session.agent.q)) * -5).tolist()
    return hook


@pytest.mark.parametrize("keep_best", [True, False])
def test_keep_best_restores_the_best_state(tmp_path, keep_best):
    spec = RunSpec.from_scene("cliff", algo="q-learning", seed=11, episodes=400, eval_every=1000, eval_episodes=10,
                              keep_best=keep_best)
    session = spec.session()
    saved = tmp_path / "agent.rlplay"
    result = run_training(spec, session, save=str(saved), on_episode=_wrecking(400, session))
    assert result["best_eval_mean_return"] == -13.0  # Q-learning's greedy path, reached long before the end
    loaded = Session.load(str(saved))
    if keep_best:
        assert result["final_state"] == "best"
        assert result["eval_mean_return"] == -13.0 == loaded.evaluate(10)[0]
        assert loaded.total_steps == result["best_at_steps"] < result["steps"]
    else:
        assert result["final_state"] == "last"
        assert result["eval_mean_return"] < -13.0  # the wrecked table was evaluated and saved
        assert loaded.total_steps == result["steps"]


def test_kept_state_is_a_copy_not_the_live_table():
    scene = load_scene("cliff")
    session = Session(scene, algo="q-learning", seed=2)
    session.set_eval_plan(eval_plan(scene, every=300, keep_best=True))
    session.run(steps=300)
    assert session.evaluations.best.steps == 300
    kept = session.evaluations.best_state["q_table"].copy()
    session.set_eval_plan(eval_plan(scene, keep_best=True))  # no more evaluations
    session.run(steps=3000)
    assert np.array_equal(session.evaluations.best_state["q_table"], kept)  # training went on without touching it
    assert not np.array_equal(session.agent.state_dict()["q_table"], kept)


def test_final_evaluation_seeds_never_meet_checkpoint_or_training_seeds(monkeypatch):
    seen: dict[str, list] = {"all": []}
    real_make_env = session_module.make_env

    def recording_make_env(scene, **kwargs):
        env = real_make_env(scene, **kwargs)
        real_reset = env.reset

        def reset(*, seed=None, options=None):
            seen["all"].append(seed)
            return real_reset(seed=seed, options=options)
        env.reset = reset
        return env

    monkeypatch.setattr(session_module, "make_env", recording_make_env)
    spec = RunSpec.from_scene("frozenlake", algo="q-learning", seed=5, episodes=600, eval_every=400,
                              checkpoint_episodes=20, eval_episodes=50)
    session = spec.session()
    training_seed = seen["all"][0]  # the training env's one seed, at its first reset
    seen["all"].clear()
    summary = run_training(spec, session)
    seeds = [s for s in seen["all"] if s is not None]
    checkpoint = {episode_seed(5, CHECKPOINT, i) for i in range(summary["evaluations"] * 20)}
    final = {episode_seed(5, FINAL, i) for i in range(50)}
    assert set(seeds) == checkpoint | final and len(seeds) == len(set(seeds))  # every episode its own seed
    assert not checkpoint & final and training_seed not in checkpoint | final
    assert summary["evaluations"] == session.total_steps // 400


def test_scene_and_flag_checks():
    base = load_scene("maze").text.replace("solved = -44.0", "")  # no train.solved
    with pytest.raises(SceneError, match="train.stop_on_solved.*train.solved"):
        parse_scene(base.replace("[train]", "[train]\neval_every = 100\nstop_on_solved = true"), "x.toml", "x")
    with pytest.raises(SceneError, match="train.keep_best.*eval_every"):
        parse_scene(base.replace("[train]", "[train]\nkeep_best = true"), "x.toml", "x")
    with pytest.raises(SceneError, match="train.eval_every"):
        parse_scene(base.replace("[train]", "[train]\neval_every = 0"), "x.toml", "x")
    with pytest.raises(RlplayError, match="--keep-best: needs evaluations"):
        RunSpec.from_scene("cliff", keep_best=True).check()
    with pytest.raises(RlplayError, match="--stop-on-solved: .* no train.solved"):
        RunSpec.from_scene("cartpole-tabular", eval_every=100, stop_on_solved=True).check()
    done = rlplay("train", "cliff", "--keep-best", "--episodes", "5")
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1 and "--eval-every" in done.stderr


def test_summary_reports_evaluations():
    done = rlplay("train", "cliff", "--algo", "q-learning", "--episodes", "300", "--seed", "1", "--eval-every", "1000",
                  "--keep-best", "--json", "--quiet")
    data = json.loads(done.stdout.strip().splitlines()[-1])
    assert data["evaluations"] == data["steps"] // 1000
    assert data["best_eval_mean_return"] == -13.0 and data["best_at_steps"] % 1000 == 0
    assert data["final_state"] == "best" and data["solved_at_steps"] <= data["best_at_steps"]
    text = rlplay("train", "cliff", "--algo", "q-learning", "--episodes", "300", "--seed", "1", "--eval-every", "1000",
                  "--keep-best", "--quiet").stdout
    assert "evaluations while training: best -13.00" in text and "the best evaluation's state" in text


def test_a_stop_during_an_evaluation_leaves_it_due_and_the_rerun_is_the_same():
    def session():
        s = Session(load_scene("frozenlake"), algo="q-learning", seed=4)
        s.set_eval_plan(eval_plan(s.scene, every=500, episodes=200))
        return s

    whole = session()
    whole.run(steps=1000)
    interrupted = session()
    calls = {"n": 0}

    def stop_in_the_first_evaluation():  # false while training; true 30 episodes into the first evaluation
        if interrupted.total_steps < 500:
            return False
        calls["n"] += 1
        return calls["n"] > 30

    interrupted.run(stop_in_the_first_evaluation, steps=1000)
    assert calls["n"] > 30  # it was stopped inside the evaluation (checked once per episode)
    assert interrupted.total_steps == 500 and interrupted.evaluations.count == 0  # not recorded
    assert interrupted.evaluations.due(interrupted.total_steps)
    interrupted.run(steps=500)  # carries on: the evaluation runs again first
    assert [r.to_json() for r in interrupted.evaluations.records] == [r.to_json() for r in whole.evaluations.records]
