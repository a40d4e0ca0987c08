"""rlplay grade: the classic bugs each fail the check that names them; correct agents pass."""

from __future__ import annotations

import os

import pytest

from rlplay.cli import main
from rlplay.core import agents
from rlplay.core.grade.checks import epsilon_check, td_checks
from rlplay.core.grade.sweeps import monte_carlo_checks, sweep_checks

AGENTS = os.path.join(os.path.dirname(os.path.dirname(__file__)), "support", "agents")
BUGS = os.path.join(AGENTS, "bugs.py")
MY_Q = os.path.join(AGENTS, "my_q.py") + ":MyQ"


def fixed_checks(name: str, reference: str) -> dict[str, bool]:
    cls = agents.agent_class(name)
    checks = td_checks(cls, reference) + [epsilon_check(cls)]
    return {c.name.split(":")[0]: c.passed for c in checks}


@pytest.mark.parametrize(("name", "reference"), [(MY_Q, "q-learning"), ("q-learning", "q-learning"),
                                                 ("sarsa", "sarsa"), ("expected-sarsa", "expected-sarsa")])
def test_correct_agents_pass_every_fixed_check(name, reference):
    assert all(fixed_checks(name, reference).values()), fixed_checks(name, reference)


@pytest.mark.parametrize(("bug", "reference", "check"), [
    ("TerminalBootstrap", "q-learning", "terminal"),
    ("SarsaMax", "sarsa", "bootstrap"),
    ("AlphaOnTarget", "q-learning", "step size"),
    ("NoEpsilon", "q-learning", "exploration"),
])
def test_each_classic_bug_fails_the_check_that_names_it(bug, reference, check):
    results = fixed_checks(f"{BUGS}:{bug}", reference)
    assert results[check] is False, results
    # ...and the checks about other things still pass, so the table points at the mistake.
    if bug in ("TerminalBootstrap", "NoEpsilon"):
        assert sum(not ok for ok in results.values()) == 1, results


def test_a_sarsa_graded_as_q_learning_fails_the_bootstrap_check():
    assert fixed_checks("sarsa", "q-learning")["bootstrap"] is False


@pytest.mark.parametrize("algo", ["value-iteration", "policy-evaluation"])
def test_model_based_built_ins_pass_the_sweep_checks_and_the_other_one_fails(algo):
    assert all(c.passed for c in sweep_checks(agents.agent_class(algo), algo))
    other = "policy-evaluation" if algo == "value-iteration" else "value-iteration"
    assert not sweep_checks(agents.agent_class(algo), other)[0].passed


def test_monte_carlo_passes_its_return_checks_and_q_learning_does_not():
    assert all(c.passed for c in monte_carlo_checks(agents.agent_class("monte-carlo")))
    assert not any(c.passed for c in monte_carlo_checks(agents.agent_class("q-learning")))


@pytest.mark.slow
def test_grade_command_exit_status_and_table(capsys):
    assert main(["grade", MY_Q, "--as", "q-learning"]) == 0
    out = capsys.readouterr().out
    assert out.count("PASS") == 9 and "9/9 checks passed" in out
    assert main(["grade", f"{BUGS}:TerminalBootstrap", "--as", "q-learning"]) == 1
    out = capsys.readouterr().out
    assert "FAIL  terminal: no bootstrap from a terminal next state" in out and "hint: if t.terminated" in out


def test_grade_refuses_an_agent_that_does_not_load(tmp_path, capsys):
    assert main(["grade", f"{tmp_path}/missing.py:X", "--as", "q-learning"]) == 2
    assert capsys.readouterr().err.strip() == f"error: {tmp_path}/missing.py: no such file"
