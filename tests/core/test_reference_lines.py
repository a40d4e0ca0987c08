"""Every grid scene's reference line (``[train] solved``) is a value its preset reaches.

The values are computed exactly from each world's transition model, within the scene's step
limit (the evaluation cap where it has none), by backward recursion over the steps left: no
sampling, so there is no noise to allow for. The descriptions must state the numbers.
"""

from __future__ import annotations

from collections import Counter
from functools import cache

import exact
import numpy as np
import pytest

from rlplay.core.envs import GridWorld
from rlplay.core.run.greedy import EVAL_CAP
from rlplay.core.run.session import Session
from rlplay.core.world.scenes import bundled_names, load_scene

GRID_SCENES = [name for name in bundled_names() if load_scene(name).is_grid]
TD_SCENES = [name for name in GRID_SCENES if load_scene(name).algo != "value-iteration"]
# A TD preset's line is found by training it on every seed of TD_SEEDS over its whole budget: slow.
# A value-iteration preset's is one converged policy, valued exactly: quick.
BY_PRESET = [pytest.param(name, marks=pytest.mark.slow) if name in TD_SCENES else name for name in GRID_SCENES]
TD_SEEDS = range(5)
TD_EVERY = 10  # episodes between exact looks at a TD preset's greedy policy
PROBABILITY_TOLERANCE = 0.005  # a success rate's line may be rounded to two places


class World:
    """A grid scene's model as arrays, its start state and the step limit its episodes run under."""

    def __init__(self, name: str) -> None:
        self.scene = load_scene(name)
        env = GridWorld(self.scene)
        self.model = exact.dense(env.P)
        self.start = env.start_state
        self.horizon = env.max_steps or EVAL_CAP  # Session.evaluate's cap where the world has no limit
        self.rewards = {r for s in env.P for a in env.P[s] for _, _, r, _ in env.P[s][a]}
        self.deterministic = all(len(out) == 1 for s in env.P for out in env.P[s].values())

    @property
    def is_success_rate(self) -> bool:
        """Reward 1 at the goal and 0 elsewhere: the expected return is the chance of success."""
        return self.rewards <= {0.0, 1.0}

    @property
    def tolerance(self) -> float:
        return PROBABILITY_TOLERANCE if self.is_success_rate else 1e-9

    def value(self, policy: np.ndarray) -> float:
        return float(exact.policy_value(self.model, policy, self.horizon)[self.start])

    def optimum(self) -> float:
        return float(exact.optimum(self.model, self.horizon).values[self.start])


def _greedy(agent, n_states: int) -> np.ndarray:
    return np.array([agent.greedy(s) for s in range(n_states)])


def _value_iteration_policy(scene, **params) -> np.ndarray:
    agent = Session(scene, params=params or None).agent
    while not agent.converged:
        agent.sweep()
    return _greedy(agent, agent.world.n_states)


@cache
def _td_greedy_values(name: str, seed: int, algo: str | None = None) -> tuple[float, ...]:
    """Exact values of a TD preset's greedy policy every TD_EVERY episodes over its budget."""
    world = World(name)
    session = Session(world.scene, algo=algo, seed=seed)
    values = []

    def look(record) -> None:
        if record.episode % TD_EVERY == 0:
            values.append(world.value(_greedy(session.agent, world.model.n_states)))

    session.run(episodes=world.scene.episodes, on_episode=look)
    return tuple(values)


@cache
def preset_value(name: str) -> float:
    """What the scene's preset reaches: its converged value-iteration policy's exact return, or
    for a TD preset the value its greedy policy holds most often over the second half of training."""
    world = World(name)
    if world.scene.algo == "value-iteration":
        return world.value(_value_iteration_policy(world.scene))
    late = [v for seed in TD_SEEDS for v in _td_greedy_values(name, seed)[world.scene.episodes // TD_EVERY // 2:]]
    return Counter(late).most_common(1)[0][0]


def _spoken(world: World, value: float) -> list[str]:
    """How a description may write the value: "86.3%" for a success rate, "-17" or "−17" for a return."""
    if world.is_success_rate:
        return [f"{value:.1%}"]
    text = f"{value:g}"
    return [text, text.replace("-", "−")]


# --- the exact helpers, on a model small enough to work out by hand -------------------------

# State 0: action 0 gambles (reward 1 and the end with chance 1/2, else the end with nothing);
# action 1 walks to state 1, from where either action collects 1 for sure. State 2 is never used.
GAMBLE_OR_WALK = {
    0: {0: [(0.5, 2, 1.0, True), (0.5, 2, 0.0, True)], 1: [(1.0, 1, 0.0, False)]},
    1: {0: [(1.0, 2, 1.0, True)], 1: [(1.0, 2, 1.0, True)]},
    2: {0: [(1.0, 2, 0.0, True)], 1: [(1.0, 2, 0.0, True)]},
}


def test_policy_value_counts_only_the_steps_left():
    walk = np.array([1, 1, 1])
    assert exact.policy_value(GAMBLE_OR_WALK, walk, horizon=1)[0] == 0.0  # the step limit cuts it short
    assert exact.policy_value(GAMBLE_OR_WALK, walk, horizon=2)[0] == 1.0
    assert exact.policy_value(GAMBLE_OR_WALK, np.array([0, 0, 0]), horizon=5)[0] == 0.5
    half_and_half = np.array([[0.5, 0.5]] * 3)
    assert exact.policy_value(GAMBLE_OR_WALK, half_and_half, horizon=2)[0] == pytest.approx(0.75)
    assert exact.policy_value(GAMBLE_OR_WALK, walk, horizon=2, gamma=0.5)[0] == pytest.approx(0.5)


def test_the_optimum_gambles_only_when_one_step_is_left():
    best = exact.optimum(GAMBLE_OR_WALK, horizon=2)
    assert best.values[0] == 1.0
    assert best.policy[0, 0] == 0 and best.policy[1, 0] == 1  # one step left: gamble; two: walk
    assert best.changes_with_steps_left
    assert exact.optimum(GAMBLE_OR_WALK, horizon=1).values[0] == 0.5


def test_policy_value_agrees_with_sampling_on_slippery_ice():
    world = World("frozenlake")
    policy = _value_iteration_policy(world.scene)
    session = Session(world.scene)
    session.agent.greedy = lambda obs: int(policy[obs])  # evaluate exactly this policy
    sampled = float(np.mean(session.evaluate(3000, seed=1)))
    exact_value = world.value(policy)
    assert abs(sampled - exact_value) < 4 * np.sqrt(exact_value * (1 - exact_value) / 3000), (sampled, exact_value)


# --- the bundled scenes --------------------------------------------------------------------

def test_the_grid_scenes_are_all_here():
    assert {"gridworld", "cliff", "frozenlake", "frozenlake8x8", "maze"} <= set(GRID_SCENES)


@pytest.mark.parametrize("name", GRID_SCENES)
def test_every_grid_scene_draws_a_reference_line(name):
    assert load_scene(name).solved is not None


@pytest.mark.parametrize("name", BY_PRESET)
def test_the_line_is_what_the_preset_reaches(name):
    world = World(name)
    assert world.scene.solved == pytest.approx(preset_value(name), abs=world.tolerance)


@pytest.mark.parametrize("name", BY_PRESET)
def test_no_preset_beats_the_optimum(name):
    world = World(name)
    assert world.optimum() >= preset_value(name) - 1e-9
    if world.deterministic:
        # Without slip the best path is a fixed one; whatever changes with the steps left is
        # only about states too far from the goal to reach it in time.
        stationary = exact.optimum(world.model, world.horizon).policy[-1]
        if world.is_success_rate:  # reward only at G: every path that gets there in time ties; γ < 1 picks one
            agent = Session(world.scene, algo="value-iteration", params={"gamma": 0.95}).agent
            while not agent.converged:
                agent.sweep()
            stationary = _greedy(agent, agent.world.n_states)
        assert world.value(stationary) == world.optimum()


@pytest.mark.parametrize("name", BY_PRESET)
def test_the_description_states_the_line_and_the_optimum(name):
    world = World(name)
    text = world.scene.description
    assert any(s in text for s in _spoken(world, preset_value(name))), (name, preset_value(name), text)
    if world.optimum() > preset_value(name) + world.tolerance / 5:
        assert any(s in text for s in _spoken(world, world.optimum())), (name, world.optimum(), text)
        assert "best" in text


@pytest.mark.slow
@pytest.mark.parametrize("name", TD_SCENES)
def test_td_presets_reach_the_line_on_every_seed(name):
    world = World(name)
    for seed in TD_SEEDS:
        assert max(_td_greedy_values(name, seed)) >= world.scene.solved, (name, seed)


@pytest.mark.slow  # value iteration three times over 64 states, 3000 sampled episodes
def test_frozenlake8x8_value_iteration_falls_short_of_the_optimum():
    world = World("frozenlake8x8")
    assert world.horizon == 200
    assert preset_value("frozenlake8x8") == pytest.approx(0.863, abs=5e-4)
    best = exact.optimum(world.model, world.horizon)
    assert best.values[world.start] == pytest.approx(0.913, abs=5e-4)
    assert best.changes_with_steps_left
    # A longer view helps but no stationary greedy policy gets there: γ 0.995 reaches 0.894.
    assert world.value(_value_iteration_policy(world.scene, gamma=0.995)) == pytest.approx(0.894, abs=5e-4)
    # Sampling agrees with the exact value of the preset's policy.
    session = Session(world.scene)
    session.run(episodes=world.scene.episodes)
    assert session.agent.converged
    assert np.array_equal(_greedy(session.agent, world.model.n_states), _value_iteration_policy(world.scene))
    sampled = float(np.mean(session.evaluate(3000)))
    assert abs(sampled - 0.863) < 4 * np.sqrt(0.863 * 0.137 / 3000), sampled


@pytest.mark.slow  # Q-learning on 3 seeds over the preset's 500 episodes, valued exactly every 10
def test_cliff_sarsa_line_is_the_safe_path_and_q_learning_finds_the_optimum():
    world = World("cliff")
    assert world.optimum() == -13.0  # one step up, eleven along the edge, one down
    assert world.scene.solved < world.optimum()  # SARSA's safer path is longer
    for seed in range(3):
        assert _td_greedy_values("cliff", seed, algo="q-learning")[-1] == world.optimum()
