"""Scene loading and validation: every bundled scene loads, every bad scene gets one clear line."""

from __future__ import annotations

import pytest

from rlplay.core import agents
from rlplay.core.errors import SceneError
from rlplay.core.params import specs
from rlplay.core.world.scenes import GridSpec, GymSpec, bundled_names, load_scene

BUNDLED = ["gridworld", "cliff", "frozenlake", "frozenlake8x8", "maze", "cartpole"]

GOOD = '''\
title = "Tiny"
description = "A small test world."
seed = 3
max_steps = 50

[env]
kind = "grid"
step_reward = -1.0
map = """
S..#
.#..
...G
"""

[agent]
algo = "q-learning"
alpha = 0.5
gamma = 0.9
epsilon = 0.1
'''

GYM = '''\
title = "Gym"
description = "A gymnasium world."

[env]
kind = "gym"
id = "CartPole-v1"

[agent]
algo = "q-learning"
'''


def _edit(old: str, new: str, base: str = GOOD):
    assert old in base, old
    return lambda: base.replace(old, new, 1)


# (case id, scene text, field named, words the message must contain)
BAD = [
    ("malformed-toml", lambda: GOOD.replace('title = "Tiny"', 'title = "Tiny'), None, ["TOML", "line 1"]),
    ("unknown-top-level-key", lambda: "colour = 'red'\n" + GOOD, "colour", ["unknown key", "title"]),
    ("unknown-env-key", _edit('kind = "grid"', 'kind = "grid"\nwidth = 4'), "env.width", ["unknown key", "map"]),
    ("unknown-agent-setting", _edit("alpha = 0.5", "alpha = 0.5\nlambda = 0.9"), "agent.lambda", ["unknown", "alpha"]),
    ("unknown-train-key", lambda: GOOD + "[train]\nepochs = 3\n", "train.epochs", ["unknown key", "episodes"]),
    ("not-rectangular", _edit(".#..", ".#."), "env.map", ["row 2", "3", "4", "rectangular"]),
    ("unknown-map-char", _edit(".#..", ".#X."), "env.map", ["row 2", "column 3", "'X'", "expected"]),
    ("no-start", _edit("S..#", "...#"), "env.map", ["no start", "exactly one"]),
    ("several-starts", _edit(".#..", ".#S."), "env.map", ["2 start", "row 1 column 1", "row 2 column 3", "exactly one"]),
    ("no-reachable-goal", lambda: GOOD.replace("...G", "..#G").replace(".#..", ".#.#"),
     "env.map", ["no goal is reachable", "row 1, column 1", "G"]),
    ("goal-behind-a-hole", lambda: GOOD.replace("...G", "..HG").replace(".#..", ".#.H"), "env.map", ["no goal is reachable"]),
    ("unknown-gym-id", _edit('id = "CartPole-v1"', 'id = "NoSuchWorld-v9"', GYM), "env.id", ["NoSuchWorld-v9", "expected"]),
    ("unknown-env-kind", _edit('kind = "grid"', 'kind = "hex"'), "env.kind", ["grid", "gym", "'hex'"]),
    ("unknown-algorithm", _edit('algo = "q-learning"', 'algo = "td-lambda"'), "agent.algo", ["td-lambda", "q-learning"]),
    ("missing-algorithm", _edit('algo = "q-learning"\n', ""), "agent.algo", ["missing"]),
    ("epsilon-above-1", _edit("epsilon = 0.1", "epsilon = 1.5"), "agent.epsilon", ["[0, 1]", "1.5"]),
    ("epsilon-below-0", _edit("epsilon = 0.1", "epsilon = -0.1"), "agent.epsilon", ["[0, 1]", "-0.1"]),
    ("gamma-above-1", _edit("gamma = 0.9", "gamma = 1.01"), "agent.gamma", ["[0, 1]", "1.01"]),
    ("gamma-below-0", _edit("gamma = 0.9", "gamma = -1"), "agent.gamma", ["[0, 1]", "-1"]),
    ("alpha-zero", _edit("alpha = 0.5", "alpha = 0"), "agent.alpha", ["(0, 1]", "got 0"]),
    ("alpha-negative", _edit("alpha = 0.5", "alpha = -0.5"), "agent.alpha", ["(0, 1]", "-0.5"]),
    ("slip-above-1", _edit("step_reward = -1.0", "step_reward = -1.0\nslip = 2.0"), "env.slip", ["1", "2"]),
    ("type-epsilon-text", _edit("epsilon = 0.1", 'epsilon = "lots"'), "agent.epsilon", ["a number", "'lots'"]),
    ("type-epsilon-bool", _edit("epsilon = 0.1", "epsilon = true"), "agent.epsilon", ["a number", "True"]),
    ("type-epsilon-list", _edit("epsilon = 0.1", "epsilon = [0.1]"), "agent.epsilon", ["a number"]),
    # A quoted number is text in TOML, not a number: a wrong type like any other.
    ("type-epsilon-quoted-number", _edit("epsilon = 0.1", 'epsilon = "0.5"'), "agent.epsilon", ["a number", "'0.5'"]),
    ("type-title", _edit('title = "Tiny"', "title = 5"), "title", ["text", "5"]),
    ("type-seed", _edit("seed = 3", "seed = 1.5"), "seed", ["an integer", "1.5"]),
    ("type-max-steps", _edit("max_steps = 50", 'max_steps = "many"'), "max_steps", ["an integer", "'many'"]),
    ("max-steps-zero", _edit("max_steps = 50", "max_steps = 0"), "max_steps", [">= 1", "0"]),
    ("type-map", lambda: GOOD.split('map = """')[0] + "map = 3\n\n[agent]\nalgo = \"q-learning\"\n", "env.map", ["text", "3"]),
    ("type-step-reward", _edit("step_reward = -1.0", 'step_reward = "minus one"'), "env.step_reward", ["a number"]),
    ("type-env-table", lambda: GOOD.split("[env]")[0] + 'env = "grid"\n[agent]\nalgo = "q-learning"\n', "env", ["a table"]),
    ("type-episodes", lambda: GOOD + "[train]\nepisodes = 2.5\n", "train.episodes", ["an integer", "2.5"]),
    ("unknown-legend-type", _edit("[agent]", '[env.legend]\nX = { type = "lava" }\n\n[agent]'), "env.legend.X.type", ["goal", "'lava'"]),
]


def _write(tmp_path, text: str):
    path = tmp_path / "bad_scene.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_good_base_scene_loads(tmp_path):
    scene = load_scene(str(_write(tmp_path, GOOD)))
    assert scene.title == "Tiny" and scene.seed == 3 and scene.max_steps == 50
    assert scene.env.rows == ("S..#", ".#..", "...G")
    assert dict(scene.agent) == {"alpha": 0.5, "gamma": 0.9, "epsilon": 0.1}
    assert load_scene(str(_write(tmp_path, GYM))).env.id == "CartPole-v1"


@pytest.mark.parametrize("case,make_text,field,words", BAD, ids=[c[0] for c in BAD])
def test_bad_scene_gets_one_clear_line(tmp_path, case, make_text, field, words):
    path = _write(tmp_path, make_text())
    with pytest.raises(SceneError) as info:
        load_scene(str(path))
    err = info.value
    message = str(err)
    assert "\n" not in message
    assert message.startswith(str(path) + ": ")
    assert err.field == field
    if field is not None:
        assert f"{path}: {field}: " in message
    for word in words:
        assert word in message, (word, message)
    if field is not None:  # (malformed TOML says where it broke: line and column)
        assert "expected" in message


def _with_setting(algo: str) -> list[tuple[str, str]]:
    return [(algo, name) for name in ("alpha", "lr") if name in specs(agents.agent_class(algo).Config)]


# Step sizes of every algorithm that has one (tabular α now; deep agents' lr once they exist).
STEP_SIZES = [pair for algo in agents.ALGORITHMS for pair in _with_setting(algo)]


def test_some_algorithm_has_a_step_size():
    assert ("q-learning", "alpha") in STEP_SIZES


@pytest.mark.parametrize("algo,name", STEP_SIZES, ids=[f"{a}-{n}" for a, n in STEP_SIZES])
@pytest.mark.parametrize("value", ["0", "-0.001"])
def test_step_size_must_be_positive(tmp_path, algo, name, value):
    cls = agents.agent_class(algo)
    base = GOOD if cls.tabular else GYM
    text = base.replace('algo = "q-learning"\n', f'algo = "{algo}"\n')
    text = text.split("[agent]")[0] + f'[agent]\nalgo = "{algo}"\n{name} = {value}\n'
    path = _write(tmp_path, text)
    with pytest.raises(SceneError) as info:
        load_scene(str(path))
    message = str(info.value)
    assert info.value.field == f"agent.{name}"
    assert message.startswith(f"{path}: agent.{name}: ") and "\n" not in message
    assert "expected" in message and ("> 0" in message or "(0," in message)


def test_every_bundled_scene_loads():
    assert bundled_names()[: len(BUNDLED)] == BUNDLED
    for name in bundled_names():
        scene = load_scene(name)
        assert scene.name == name
        assert scene.title and scene.description and "\n" not in scene.description
        assert scene.algo in agents.ALGORITHMS
        agents.make_config(scene.algo, dict(scene.agent))


def test_bundled_presets_are_what_the_issue_asks_for():
    cliff = load_scene("cliff")
    assert isinstance(cliff.env, GridSpec) and cliff.env.shape == (4, 12) and cliff.env.step_reward == -1.0
    assert cliff.algo == "sarsa"
    config = agents.make_config("sarsa", dict(cliff.agent))
    assert (config.epsilon, config.alpha, config.gamma, config.epsilon_decay) == (0.1, 0.5, 1.0, 1.0)
    assert cliff.env.legend["C"].reward == -100.0 and cliff.env.legend["C"].on_enter == "restart"
    cartpole = load_scene("cartpole")
    assert isinstance(cartpole.env, GymSpec) and cartpole.env.id == "CartPole-v1"
    for name in ("frozenlake", "frozenlake8x8"):
        lake = load_scene(name)
        assert lake.env.slip == pytest.approx(2 / 3)


def test_unknown_scene_name_and_missing_file_are_one_line(tmp_path):
    with pytest.raises(SceneError) as info:
        load_scene("no-such-scene")
    assert "no-such-scene" in str(info.value) and "cliff" in str(info.value) and "\n" not in str(info.value)
    missing = tmp_path / "nowhere.toml"
    with pytest.raises(SceneError) as info:
        load_scene(str(missing))
    assert str(info.value) == f"{missing}: no such file"


def test_undecodable_file_is_one_line(tmp_path):
    path = tmp_path / "binary.toml"
    path.write_bytes(b"\xff\xfe\x00title")
    with pytest.raises(SceneError) as info:
        load_scene(str(path))
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)


def test_a_folder_named_like_a_bundled_scene_does_not_hide_it(tmp_path, monkeypatch):
    # `rlplay train maze` from a project folder that happens to hold a `maze/` directory.
    monkeypatch.chdir(tmp_path)
    (tmp_path / "maze").mkdir()
    assert load_scene("maze").title == "Maze"


def test_a_scene_path_without_toml_suffix_still_loads(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "myworld").write_text(GOOD)
    assert load_scene("myworld").title == "Tiny"
