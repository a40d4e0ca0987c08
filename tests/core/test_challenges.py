"""Each challenge target against a solution and a non-solution; the [challenge] table's errors."""

import json

import pytest

from rlplay.cli import main
from rlplay.core.challenge.check import check
from rlplay.core.errors import SceneError
from rlplay.core.world.scenes import load_scene, parse_scene

PLANNING = [  # (scene, target, a setting that meets it, one that does not)
    ("bridge", "cross", {"slip": 0.0}, {}),
    ("bridge", "cross", {"slip": 0.0}, {"gamma": 0.99}),
    ("discount-grid", "a", {"gamma": 0.3, "slip": 0.0}, {}),
    ("discount-grid", "b", {"gamma": 0.3, "slip": 0.2}, {"gamma": 0.3, "slip": 0.0}),
    ("discount-grid", "c", {"gamma": 0.9, "slip": 0.0}, {}),
    ("discount-grid", "d", {"gamma": 0.9, "slip": 0.2}, {"slip": 0.0}),
    ("discount-grid", "e", {"step_reward": 2.0}, {"step_reward": 0.5}),
]


@pytest.mark.parametrize("scene,target,solution,wrong", PLANNING)
def test_planning_targets_hold_for_a_solution_and_not_for_a_non_solution(scene, target, solution, wrong):
    loaded = load_scene(scene)
    assert check(loaded, solution).met(target)
    assert not check(loaded, wrong).met(target)


def test_the_bridge_allows_one_change_only():
    result = check(load_scene("bridge"), {"slip": 0.0, "gamma": 0.99})
    assert result.rule and "allows 1" in result.rule
    assert result.targets[0].met and not result.met("cross")  # the path crosses, the rules are broken


def test_a_discount_grid_setting_meets_only_its_own_target():
    met = check(load_scene("discount-grid"), {"gamma": 0.3, "slip": 0.0})
    assert [t.target.name for t in met.targets if met.met(t.target.name)] == ["a"]


LEARNING = [
    ("cliff-no-loop", "goal", {"epsilon": 0.2, "alpha": 0.3}, {}),
    ("cliff-edge", "edge", {"alpha": 0.5}, {}),
    ("windy-fast", "fast", {"epsilon": 0.05, "alpha": 0.3}, {}),
]


@pytest.mark.slow
@pytest.mark.parametrize("scene,target,solution,wrong", LEARNING)
def test_learning_targets_are_checked_over_ten_seeds(scene, target, solution, wrong):
    loaded = load_scene(scene)
    good, bad = check(loaded, solution), check(loaded, wrong)
    assert good.met(target) and good.targets[0].why == "10 of 10 seeds"
    assert not bad.met(target) and not bad.targets[0].why.startswith("10 of 10")


def test_cli_json_exit_codes_and_the_record_of_met_targets(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("RLPLAY_DATA_DIR", str(tmp_path))
    assert main(["challenge", "bridge", "--slip", "0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"targets": {"cross": True}}
    assert json.loads((tmp_path / "challenges.json").read_text()) == {"bridge": ["cross"]}
    assert main(["challenge", "bridge", "--gamma", "2"]) == 2
    assert capsys.readouterr().err.strip() == "error: --gamma: expected a number in (0, 1], got 2"
    assert main(["challenge", "bridge", "--slip", "x"]) == 2
    assert main(["challenges"]) == 0
    out = capsys.readouterr().out
    assert "[x] cross" in out and "[ ] a" in out


def _scene(challenge: str) -> str:
    text = (load_scene("bridge").text.split("[challenge]")[0])
    return text + challenge


@pytest.mark.parametrize("table,field", [
    ('[challenge]\nvary = ["speed"]\n[challenge.targets.x]\ntext = "t"\nexit = "X"\n', "challenge.vary"),
    ('[challenge]\nvary = ["slip"]\n[challenge.targets.x]\ntext = "t"\nexit = "Q"\n', "challenge.targets.x.exit"),
    ('[challenge]\nvary = ["slip"]\n[challenge.targets.x]\ntext = "t"\nexit = "X"\ncliff = "maybe"\n', "challenge.targets.x.cliff"),
    ('[challenge]\nvary = ["slip"]\n[challenge.targets.x]\nexit = "X"\n', "challenge.targets.x.text"),
    ('[challenge]\nvary = ["slip"]\n[challenge.targets.x]\ntext = "t"\nexit = "X"\nlearn = { seeds = 3 }\n', "challenge.targets.x.learn.episodes"),
    ('[challenge]\nvary = ["slip"]\ncolour = 1\n[challenge.targets.x]\ntext = "t"\nexit = "X"\n', "challenge.colour"),
])
def test_a_bad_challenge_table_names_its_field(table, field):
    with pytest.raises(SceneError) as info:
        parse_scene(_scene(table), source="mine.toml", name="mine")
    assert f"mine.toml: {field}:" in str(info.value)
