"""The textbook's other tabular methods: SARSA(λ), Watkins's Q(λ), Dyna-Q, Monte Carlo control,
random tie-breaking, and Tuple observations (Blackjack); each update against hand arithmetic,
each checked against the result the book shows for it."""

from __future__ import annotations

import blackjack_dp
import gymnasium as gym
import numpy as np
import pytest

from rlplay.core import agents
from rlplay.core.agents import Transition, World
from rlplay.core.envs import make_env
from rlplay.core.envs.discrete_tuple import TupleIndex
from rlplay.core.run.session import Session
from rlplay.core.run.training import RunSpec, run_training
from rlplay.core.world.scenes import load_scene

NEW = ("sarsa-lambda", "q-lambda", "dyna-q", "monte-carlo")


def _agent(algo: str, n_states: int = 3, n_actions: int = 2, **params):
    world = World(gym.spaces.Discrete(n_states), gym.spaces.Discrete(n_actions), tuple(map(str, range(n_actions))))
    return agents.agent_class(algo)(world, agents.make_config(algo, params), seed=0)


def _t(s, a, r, s2, terminated=False, truncated=False) -> Transition:
    return Transition(s, a, r, s2, terminated, truncated)


# --- one update, by hand -------------------------------------------------------------------
def test_sarsa_lambda_spreads_one_td_error_along_the_trace():
    agent = _agent("sarsa-lambda", alpha=0.5, gamma=0.9, lam=0.8, epsilon=0.0)
    agent.q[1] = [0.0, 2.0]  # a' = 1, greedy
    first = agent.learn(_t(0, 0, 1.0, 1))
    assert (first.td_target, first.td_error, first.next_action) == (pytest.approx(2.8), pytest.approx(2.8), 1)
    assert agent.q[0][0] == pytest.approx(1.4)  # 0 + 0.5 · 2.8 · 1
    assert agent.traces == {(0, 0): pytest.approx(0.72)}  # γλ = 0.72
    second = agent.learn(_t(1, 1, 0.0, 2, terminated=True))
    assert second.td_error == pytest.approx(-2.0)
    assert agent.q[1][1] == pytest.approx(1.0)  # 2 + 0.5 · (−2) · 1
    assert agent.q[0][0] == pytest.approx(1.4 - 0.72)  # 1.4 + 0.5 · (−2) · 0.72: the earlier pair moves too
    assert second.note.startswith("traces: 2 pairs updated, largest change 1")


@pytest.mark.parametrize("kind,expected", [("accumulating", (1.0 * 0.72 + 1.0) * 0.72), ("replacing", 0.72)])
def test_accumulating_traces_add_up_replacing_ones_reset_to_one(kind, expected):
    agent = _agent("sarsa-lambda", alpha=0.5, gamma=0.9, lam=0.8, epsilon=0.0, traces=kind)
    agent.q[0] = [1.0, 0.0]
    agent.learn(_t(0, 0, 0.0, 0))
    agent.learn(_t(0, 0, 0.0, 0))
    assert agent.traces[(0, 0)] == pytest.approx(expected)


def test_q_lambda_bootstraps_from_the_max_and_cuts_traces_after_an_exploratory_action():
    for algo, target, traces in (("q-lambda", 1.0 + 0.9 * 2.0, {}), ("sarsa-lambda", 1.0, {(0, 0): pytest.approx(0.72)})):
        agent = _agent(algo, alpha=0.5, gamma=0.9, lam=0.8)
        agent.q[1] = [0.0, 2.0]
        agent.epsilon_greedy = lambda s: 0  # the next action is the non-greedy one: exploratory
        update = agent.learn(_t(0, 0, 1.0, 1))
        assert update.td_target == pytest.approx(target) and update.next_action == 0
        assert agent.traces == traces
        assert ("traces cut" in update.note) == (algo == "q-lambda")
    agent = _agent("q-lambda", alpha=0.5, gamma=0.9, lam=0.8)
    agent.q[1] = [2.0, 2.0]
    agent.epsilon_greedy = lambda s: 0  # ties with the best: greedy, the trace lives on
    agent.learn(_t(0, 0, 1.0, 1))
    assert agent.traces == {(0, 0): pytest.approx(0.72)}


def test_traces_reset_at_the_end_of_every_episode():
    agent = _agent("sarsa-lambda", epsilon=0.0)
    agent.learn(_t(0, 0, 0.0, 1))
    assert agent.traces
    agent.end_episode()
    assert agent.traces == {}


def test_dyna_q_plans_with_the_pairs_its_model_has_seen():
    agent = _agent("dyna-q", alpha=0.5, gamma=0.9, planning_steps=1)
    agent.q[1] = [2.0, 0.0]
    update = agent.learn(_t(0, 0, 1.0, 1))
    assert (update.q_before, update.q_after) == (0.0, pytest.approx(1.4))  # the real update: 0.5 · (1 + 0.9 · 2)
    assert agent.q[0][0] == pytest.approx(2.1)  # then one planning update from Model(0, 0): 1.4 + 0.5 · (2.8 − 1.4)
    assert agent.model == {(0, 0): (1.0, 1, False)}
    assert "then 1 planning update;" in update.note


def test_prioritized_sweeping_updates_the_predecessors_of_a_changed_state():
    agent = _agent("dyna-q", alpha=0.5, gamma=0.9, planning_steps=5, prioritized=True)
    first = agent.learn(_t(0, 0, 0.0, 1))
    assert agent.q[0][0] == 0.0 and "then 0 prioritized" in first.note  # nothing changed: nothing queued
    second = agent.learn(_t(1, 0, 1.0, 2, terminated=True))
    # Real: Q(1,0) = 0.5. Queue (1,0) with |δ| = 1: Q(1,0) = 0.5 + 0.5 · 0.5 = 0.75; its predecessor (0,0)
    # queued with |0 + 0.9 · 0.75 − 0| = 0.675: Q(0,0) = 0.5 · 0.675. Then the queue is empty.
    assert agent.q[1][0] == pytest.approx(0.75)
    assert agent.q[0][0] == pytest.approx(0.3375)
    assert "2 prioritized planning updates (0 queued)" in second.note


def test_monte_carlo_averages_first_visit_returns_at_the_episode_end():
    agent = _agent("monte-carlo", gamma=0.5)
    steps = [_t(0, 0, 1.0, 1), _t(1, 1, 2.0, 0), _t(0, 0, 3.0, 2), _t(2, 1, 4.0, 2, terminated=True)]
    for t in steps[:-1]:
        update = agent.learn(t)
        assert update.kind == "stored" and "no update until the episode ends" in update.note
    assert agent.q == [[0.0, 0.0]] * 3
    last = agent.learn(steps[-1])
    # G3 = 4, G2 = 3 + 0.5·4 = 5, G1 = 2 + 0.5·5 = 4.5, G0 = 1 + 0.5·4.5 = 3.25; (0,0) counts its first visit only.
    assert agent.q[0][0] == pytest.approx(3.25) and agent.q[1][1] == pytest.approx(4.5) and agent.q[2][1] == pytest.approx(4.0)
    assert last.kind == "episode" and "3 first visits updated; returns G: 3.25, 4.5, 4" in last.note
    agent.end_episode()
    agent.learn(_t(0, 0, 1.25, 2, terminated=True))
    assert agent.q[0][0] == pytest.approx((3.25 + 1.25) / 2)  # the average of two episodes' returns
    assert agent.visits[0][0] == 2


def test_monte_carlo_cut_by_a_time_limit_estimates_the_rest_of_the_return():
    agent = _agent("monte-carlo", gamma=0.5)
    agent.q[2] = [3.0, 5.0]
    update = agent.learn(_t(0, 0, 1.0, 2, truncated=True))
    assert agent.q[0][0] == pytest.approx(1.0 + 0.5 * 5.0) and "tail estimated" in update.note


def test_monte_carlo_with_exploring_starts_opens_every_episode_at_random():
    agent = _agent("monte-carlo", n_actions=4, epsilon=0.0, exploring_starts=True)
    agent.q[0] = [0.0, 0.0, 5.0, 0.0]
    firsts = []
    for _ in range(400):
        firsts.append(agent.act(0))
        agent.learn(_t(0, firsts[-1], 0.0, 0))
        assert agent.act(0) == 2  # after the first action: greedy (ε = 0)
        agent.learn(_t(0, 2, 0.0, 1, terminated=True))
        agent.end_episode()
        agent.q[0] = [0.0, 0.0, 5.0, 0.0]
    assert set(firsts) == {0, 1, 2, 3} and max(np.bincount(firsts)) < 140


# --- random tie-breaking -----------------------------------------------------------------
def test_ties_are_broken_at_random_while_acting_and_by_a_fixed_order_in_evaluation():
    agent = _agent("q-learning", n_states=50, n_actions=4, epsilon=0.0)
    acted = [agent.act(s) for s in range(50) for _ in range(20)]
    assert min(np.bincount(acted, minlength=4)) > 150  # all four, about equally: not the first of ties
    greedy = [agent.greedy(s) for s in range(50)]
    assert greedy == [agent.greedy(s) for s in range(50)] and len(set(greedy)) == 4
    assert agent.view(0).greedy.tolist() == greedy
    first = _agent("q-learning", n_states=50, n_actions=4, epsilon=0.0, ties="first")
    assert {first.act(s) for s in range(50)} == {0} and {first.greedy(s) for s in range(50)} == {0}


def test_evaluating_between_steps_leaves_training_as_it_was():
    scene = load_scene("dyna-maze")
    plain, evaluated = (Session(scene, algo="q-learning", seed=3) for _ in range(2))
    plain.run(steps=600)
    for _ in range(3):
        evaluated.run(steps=200)
        evaluated.evaluate(2)
    assert evaluated.agent.q == plain.agent.q


# --- Tuple observations ------------------------------------------------------------------
def test_a_tuple_of_discrete_observations_is_one_index_and_back():
    codec = TupleIndex(gym.spaces.Tuple((gym.spaces.Discrete(32), gym.spaces.Discrete(11), gym.spaces.Discrete(2))))
    assert codec.n == 704
    assert codec.index((14, 10, 1)) == 14 * 22 + 10 * 2 + 1 and codec.parts(codec.index((14, 10, 1))) == (14, 10, 1)
    shifted = TupleIndex(gym.spaces.Tuple((gym.spaces.Discrete(3, start=5), gym.spaces.Discrete(2))))
    assert [shifted.parts(i) for i in range(6)] == [(5, 0), (5, 1), (6, 0), (6, 1), (7, 0), (7, 1)]
    env = make_env(load_scene("blackjack"), discrete_obs=True)
    obs, _ = env.reset(seed=0)
    assert env.observation_space == gym.spaces.Discrete(704) and isinstance(obs, int)
    assert env.codec.parts(obs) == tuple(int(v) for v in env.unwrapped._get_obs())
    env.close()


# --- the book's results ------------------------------------------------------------------
@pytest.mark.slow  # 3 settings × 8 seeds × 30 episodes
def test_dyna_q_planning_reproduces_figure_8_2():
    scene = load_scene("dyna-maze")
    curves = {}
    for n in (0, 5, 50):
        lengths = []
        for seed in range(8):
            session = Session(scene, seed=seed, params={"planning_steps": n})
            records = []
            session.run(episodes=30, on_episode=records.append, publish_hz=0)
            lengths.append([r.length for r in records])
        curves[n] = np.mean(lengths, axis=0)  # steps per episode, averaged over seeds
    # 50 planning steps: near the shortest path (14) by episode 3; 5: within about 5 more; none: ~25 episodes.
    assert curves[50][2:].mean() < 20 and curves[5][6:].mean() < 21
    assert curves[0][4:10].mean() > 100 and curves[0][25:].mean() < 40
    early = {n: curves[n][1:10].mean() for n in curves}
    assert early[50] < early[5] < early[0] / 3


def _episodes_to_shortest_path(scene, algo, seed, cap):
    """Training episodes until the greedy policy walks the shortest path (44 steps), or cap + 1."""
    session = Session(scene, algo=algo, seed=seed)
    for episode in range(1, cap + 1):
        session.run(episodes=1, publish_hz=0)
        if greedy_steps_to_goal(session, 44) == 44:
            return episode
    return cap + 1


def greedy_steps_to_goal(session, cap):
    """Steps the greedy policy takes to end the episode, or None if it has not within ``cap``."""
    env = make_env(session.scene)
    obs, _ = env.reset(seed=0)
    for step in range(1, cap + 1):
        obs, _, terminated, _, _ = env.step(session.agent.greedy(obs))
        if terminated:
            return step
    return None


@pytest.mark.slow  # 2 algorithms × 5 seeds × up to 30 episodes, a greedy walk after each
def test_sarsa_lambda_finds_the_shortest_path_in_far_fewer_episodes_than_one_step_sarsa():
    scene = load_scene("maze-lambda")
    seeds = range(5)
    traces = sorted(_episodes_to_shortest_path(scene, "sarsa-lambda", seed, 30) for seed in seeds)
    one_step = sorted(_episodes_to_shortest_path(scene, "sarsa", seed, 30) for seed in seeds)
    assert traces[2] <= 25 and one_step[2] > 30, (traces, one_step)  # medians


@pytest.mark.slow  # 30,000 episodes
def test_monte_carlo_es_learns_blackjack_close_to_the_exact_optimum():
    optimum, best = blackjack_dp.optimal_policy(), blackjack_dp.expected_return(None)
    assert best == pytest.approx(-0.0431, abs=1e-4)
    session = Session(load_scene("blackjack"), seed=11)
    session.run(episodes=30_000, publish_hz=0)
    codec = session.env.codec
    policy = lambda obs: session.agent.greedy(codec.index(obs))  # noqa: E731
    right = sum(policy(obs) == action for obs, action in optimum.items())
    assert right >= 165, right  # of 200 (seeds at random: 20,000 episodes 167-175, 30,000 173-178, 200,000 184-195)
    assert blackjack_dp.expected_return(policy) > best - 0.03
    assert all(policy((20, dealer, ace)) == blackjack_dp.STICK for dealer in range(1, 11) for ace in (0, 1))


@pytest.mark.slow  # 8000 sampled games
def test_the_blackjack_dp_is_gymnasiums_game():
    optimum = blackjack_dp.optimal_policy()
    # Figure 5.2: no usable ace, stick on 13-16 against 2-6 only, on 12 against 4-6; with one, 18 sticks against 2-8.
    assert [d for d in range(1, 11) if optimum[(13, d, 0)] == blackjack_dp.STICK] == [2, 3, 4, 5, 6]
    assert [d for d in range(1, 11) if optimum[(12, d, 0)] == blackjack_dp.STICK] == [4, 5, 6]
    assert [d for d in range(1, 11) if optimum[(18, d, 1)] == blackjack_dp.STICK] == [2, 3, 4, 5, 6, 7, 8]
    env = gym.make("Blackjack-v1", sab=True)
    returns = []
    for i in range(8000):
        obs, _ = env.reset(seed=i)
        while True:
            obs, reward, terminated, truncated, _ = env.step(optimum.get(obs, blackjack_dp.HIT))
            if terminated or truncated:
                break
        returns.append(reward)
    env.close()
    sigma = np.std(returns) / np.sqrt(len(returns))
    assert abs(np.mean(returns) - blackjack_dp.expected_return(None)) < 4 * sigma


# --- the run: live settings, save and load, determinism -----------------------------------
@pytest.mark.parametrize("algo", ["sarsa-lambda", "q-lambda"])
def test_lambda_is_live_it_sets_the_decay_of_the_next_step(algo):
    session = Session(load_scene("maze-lambda"), algo=algo, seed=0)
    session.run(steps=50)
    session.set_hyperparameter("lam", 0.5)
    while "traces cut" in (result := session.step()).update.note:
        pass
    t = result.transition
    assert session.agent.traces[(t.obs, t.action)] == pytest.approx(0.95 * 0.5)


def test_planning_steps_are_live():
    session = Session(load_scene("dyna-maze"), seed=0)
    session.run(steps=20)
    session.set_hyperparameter("planning_steps", 7)
    assert "then 7 planning updates" in session.step().update.note
    session.set_hyperparameter("planning_steps", 0)
    assert "then 0 planning updates" in session.step().update.note


def test_monte_carlo_step_size_is_live():
    session = Session(load_scene("blackjack"), seed=0)
    session.run(episodes=50)
    session.set_hyperparameter("alpha", 1.0)
    while (result := session.step()).episode is None:
        pass
    t, update = result.transition, result.update
    assert update.kind == "episode" and session.agent.q[t.obs][t.action] == update.td_target  # α = 1: Q = G


SCENES = {"sarsa-lambda": "maze-lambda", "q-lambda": "maze-lambda", "dyna-q": "dyna-maze", "monte-carlo": "blackjack"}


@pytest.mark.parametrize("algo", NEW)
def test_save_load_evaluate_round_trip(tmp_path, algo):
    session = Session(load_scene(SCENES[algo]), algo=algo, seed=2)
    session.run(episodes=300 if algo == "monte-carlo" else 5)
    path = str(tmp_path / "agent.rlplay")
    session.save(path)
    loaded = Session.load(path)
    assert loaded.algo == algo and loaded.hyperparameters() == session.hyperparameters()
    for key, value in session.agent.state_dict().items():
        assert np.asarray(loaded.agent.state_dict()[key]).tobytes() == np.asarray(value).tobytes(), key
    assert loaded.evaluate(20, seed=1) == session.evaluate(20, seed=1)


@pytest.mark.parametrize("algo,params", [(a, ()) for a in NEW] + [("dyna-q", (("prioritized", "--set", True),)),
                                                                   ("sarsa-lambda", (("traces", "--set", "accumulating"),))])
def test_same_seed_gives_byte_identical_metrics(tmp_path, algo, params):
    scene = "blackjack" if algo == "monte-carlo" else "dyna-maze"
    spec = RunSpec.from_scene(scene, algo=algo, seed=4, episodes=400 if algo == "monte-carlo" else 8,
                              settings=params, eval_every=100, checkpoint_episodes=3, eval_episodes=10)
    files = []
    for i in range(2):
        files.append(tmp_path / f"{i}.jsonl")
        run_training(spec, metrics=str(files[-1]))
    assert files[0].read_bytes() == files[1].read_bytes() and b"eval" in files[0].read_bytes()
    other = tmp_path / "other.jsonl"
    run_training(spec.with_(seed=5), metrics=str(other))
    assert other.read_bytes() != files[0].read_bytes()
