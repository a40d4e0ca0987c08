"""GridWorld is a real gymnasium env, and the bundled classics match gymnasium's own exactly."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.env_match import check_environments_match
from gymnasium.wrappers import TransformReward

import rlplay  # noqa: F401  (registers rlplay/GridWorld-v0)
from rlplay.core.envs import GridWorld
from rlplay.core.world.scenes import bundled_names, load_scene

GRID_SCENES = [name for name in bundled_names() if load_scene(name).is_grid]
CLASSICS = [("cliff", "CliffWalking-v1"), ("frozenlake", "FrozenLake-v1"), ("frozenlake8x8", "FrozenLake8x8-v1")]


def test_the_classic_grids_are_bundled():
    assert {"gridworld", "cliff", "frozenlake", "frozenlake8x8", "maze"} <= set(GRID_SCENES)


@pytest.mark.parametrize("scene", GRID_SCENES)
def test_env_checker_passes_without_warnings(scene):
    # Made through gymnasium.make so the checker can also try the ANSI render mode from the spec.
    env = gym.make("rlplay/GridWorld-v0", scene=scene, render_mode="ansi")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    env.close()


def test_registered_id_gives_the_default_gridworld_and_takes_a_scene():
    default = gym.make("rlplay/GridWorld-v0")
    assert default.unwrapped.scene.name == "gridworld"
    assert default.unwrapped.scene.env == load_scene("gridworld").env
    cliff = gym.make("rlplay/GridWorld-v0", scene="cliff")
    assert cliff.unwrapped.scene.name == "cliff"
    assert cliff.observation_space.n == 48
    obs, _ = cliff.reset(seed=0)
    assert obs == 36
    default.close()
    cliff.close()


def test_a_scene_file_path_works_as_the_scene(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text('title = "t"\ndescription = "d"\n[env]\nkind = "grid"\nmap = "S.G"\n'
                    '[agent]\nalgo = "q-learning"\n')
    env = gym.make("rlplay/GridWorld-v0", scene=str(path))
    env.reset(seed=0)
    assert env.step(1)[0] == 1
    obs, reward, terminated, truncated, _ = env.step(1)
    assert (obs, reward, terminated, truncated) == (2, 0.0, True, False)
    env.close()


def _model_mismatches(ours: GridWorld, theirs, states) -> list:
    bad = []
    for s in states:
        for a in range(4):
            mine, ref = ours.P[s][a], theirs.P[s][a]
            same = len(mine) == len(ref) and all(
                int(m[1]) == int(r[1]) and float(m[2]) == float(r[2]) and bool(m[3]) == bool(r[3])
                and abs(m[0] - r[0]) <= 1e-12
                for m, r in zip(mine, ref)
            )
            if not same:
                bad.append((s, a, mine, ref))
    return bad


@pytest.mark.parametrize("scene,gym_id", CLASSICS)
def test_transition_model_matches_gymnasium(scene, gym_id):
    ours = GridWorld(scene)
    theirs = gym.make(gym_id)
    ref = theirs.unwrapped
    assert ours.observation_space == theirs.observation_space
    assert ours.action_space == theirs.action_space
    states = list(range(ref.observation_space.n))
    if gym_id == "CliffWalking-v1":
        # rlplay makes the goal absorbing (like FrozenLake); gymnasium's CliffWalking computes ordinary
        # moves out of the goal state, from which no episode ever acts (reaching it terminates).
        # Compare every state an agent can act from: all but the terminal goal.
        goal = 47
        assert all(t[3] for a in range(4) for t in ours.P[goal][a])
        states.remove(goal)
    assert _model_mismatches(ours, ref, states) == []
    theirs.close()


@pytest.mark.parametrize("scene,gym_id", CLASSICS)
def test_time_limit_and_start_state_match_gymnasium(scene, gym_id):
    ours = GridWorld(scene)
    assert ours.max_steps == gym.spec(gym_id).max_episode_steps  # None for the cliff
    assert load_scene(scene).max_steps == gym.spec(gym_id).max_episode_steps
    theirs = gym.make(gym_id)
    assert ours.reset(seed=3)[0] == theirs.reset(seed=3)[0]
    theirs.close()


@pytest.mark.parametrize("scene,gym_id", CLASSICS)
def test_sampled_rollouts_match_gymnasium(scene, gym_id):
    # Same seed, same actions: the same trajectories, slips included, with nothing copied between the
    # two: both draw the start from the generator at reset, then one uniform per slippery step and
    # pick the first outcome whose cumulative probability exceeds it. The cliff needs no draws at all.
    ours, theirs = GridWorld(scene), gym.make(gym_id)
    actions = np.random.default_rng(7).integers(4, size=5000)
    k, episodes, steps = 0, 0, 0
    while k < len(actions) and episodes < 200:
        seed = 100 + episodes
        assert ours.reset(seed=seed)[0] == theirs.reset(seed=seed)[0]
        for _ in range(1000):
            a = int(actions[k % len(actions)])
            k += 1
            o1, r1, te1, tr1, _ = ours.step(a)
            o2, r2, te2, tr2, _ = theirs.step(a)
            steps += 1
            assert (int(o1), float(r1), bool(te1)) == (int(o2), float(r2), bool(te2)), (episodes, steps)
            # Gymnasium's TimeLimit also flags truncation on a step that terminates at the limit.
            assert bool(tr1) == (bool(tr2) and not bool(te2))
            if te1 or tr1:
                break
        episodes += 1
    assert steps > 500
    theirs.close()


@pytest.mark.parametrize("scene,gym_id", CLASSICS)
def test_gymnasium_finds_the_same_trajectories_for_the_same_seed(scene, gym_id):
    # gymnasium's own check, on the registered id: same seed, same sampled actions, every step and
    # reset compared. Its envs' rewards are ints here and ours floats: compared as numbers. The
    # probability in info differs in the last bit (1 − 2/3 against 1/3): keys compared.
    ours = gym.make("rlplay/GridWorld-v0", scene=scene)
    theirs = TransformReward(gym.make(gym_id), float)
    for seed in range(4):
        check_environments_match(ours, theirs, num_steps=1500, seed=seed, info_comparison="keys-equivalence")
    ours.close()
    theirs.close()


@pytest.mark.parametrize("scene,gym_id", CLASSICS)
def test_spec_reports_the_step_limit_as_gymnasium_does(scene, gym_id):
    env = gym.make("rlplay/GridWorld-v0", scene=scene)
    assert env.spec.max_episode_steps == gym.make(gym_id).spec.max_episode_steps == load_scene(scene).max_steps
    env.close()


@pytest.mark.parametrize("scene", GRID_SCENES)
def test_every_grid_scene_reports_its_own_step_limit(scene):
    env = gym.make("rlplay/GridWorld-v0", scene=scene)
    assert env.spec.max_episode_steps == load_scene(scene).max_steps
    assert env.spec.id == "rlplay/GridWorld-v0" and env.spec.kwargs["scene"] == scene
    # A spec re-made by gymnasium keeps the limit, and the env still cuts at the same step.
    again = gym.make(env.spec)
    assert again.spec.max_episode_steps == load_scene(scene).max_steps
    env.close()
    again.close()
    assert GridWorld(scene).spec is None  # built directly, not by gymnasium.make: no spec, as for any env


def test_cliff_is_deterministic_and_the_cliff_sends_back_to_start():
    env = GridWorld("cliff")
    env.reset(seed=0)
    obs, reward, terminated, truncated, _ = env.step(1)  # right, into the cliff
    assert (obs, reward, terminated, truncated) == (36, -100.0, False, False)
    path = [0] + [1] * 11 + [2]  # up, along the top of the cliff, down onto G
    total = 0.0
    for a in path:
        obs, reward, terminated, truncated, _ = env.step(a)
        total += reward
    assert (obs, terminated, total) == (47, True, -13.0)


def test_ansi_render_draws_the_agent():
    env = GridWorld("cliff", render_mode="ansi")
    env.reset(seed=0)
    env.step(0)
    text = env.render()
    lines = text.splitlines()
    assert len(lines) == 4 and all(len(line) == 12 for line in lines)
    assert lines[2][0] == "A" and lines[3] == "SCCCCCCCCCCG"
    assert GridWorld("cliff").render() is None  # no render mode, no output


def test_episode_at_the_step_limit_is_truncated_not_terminated():
    env = GridWorld("gridworld")
    assert env.max_steps == 100
    env.reset(seed=0)
    for i in range(1, 101):
        obs, _, terminated, truncated, _ = env.step(3)  # walk into the left wall forever
        assert not terminated
        assert truncated == (i == 100)
    short = GridWorld("cliff", max_steps=5)
    short.reset(seed=0)
    flags = [short.step(0)[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]


def test_slippery_model_probabilities_sum_to_one():
    env = GridWorld("frozenlake8x8")
    for s in env.P:
        for a in env.P[s]:
            assert abs(sum(p for p, *_ in env.P[s][a]) - 1.0) < 1e-12
