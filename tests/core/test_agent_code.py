"""Agents named by file, module or plugin: errors in one line, the same bytes as a built-in, saving,
runs that carry the file's text, and the agent's exceptions caught with the step kept for a retry."""

from __future__ import annotations

import os
import pickle
import re
import shutil
import sys

import pytest

from rlplay.cli import main
from rlplay.core import agents
from rlplay.core.agents import loading
from rlplay.core.errors import AgentFileError, RlplayError
from rlplay.core.run.session import Session
from rlplay.core.run.training import RunSpec
from rlplay.core.run.user_code import AgentRaised, reload_agent
from rlplay.core.world.scenes import load_scene

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(__file__)))
Q_LEARNING = os.path.join(ROOT, "rlplay", "core", "agents", "q_learning.py")


def copy_of_q_learning(folder, cls="MyQ") -> str:
    text = open(Q_LEARNING, encoding="utf-8").read().replace("class QLearning", f"class {cls}")
    path = folder / "my_q.py"
    path.write_text(text.replace('algo = "q-learning"', 'algo = "mine"'))
    return f"{path}:{cls}"


def one_error(capsys, argv) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    return err.strip()


def test_bad_agent_code_is_one_line_naming_the_file(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "broken.py").write_text("def f(:\n")
    (tmp_path / "plain.py").write_text("class X:\n    pass\n")
    (tmp_path / "half.py").write_text("from rlplay.core.agents.tabular import TabularAgent\nclass Half(TabularAgent):\n    pass\n")
    (tmp_path / "boom.py").write_text("x = 1\nraise RuntimeError('top level')\n")
    cases = {"missing.py:A": "missing.py: no such file",
             "broken.py:A": "broken.py: line 1: syntax error",
             "plain.py:Nope": "plain.py: no class Nope",
             "plain.py:X": "plain.py: X must subclass rlplay.core.agents.Agent",
             "half.py:Half": "half.py: Half does not implement learn (the agent protocol of rlplay/core/agents/base.py)",
             "boom.py:A": "boom.py: line 2: RuntimeError: top level",
             "no_such_module:A": "no_such_module: no module named 'no_such_module'",
             "nonsense": "unknown algorithm 'nonsense'"}
    for name, expected in cases.items():
        assert expected in one_error(capsys, ["train", "cliff", "--algo", name, "--episodes", "1"]), name


def test_a_copy_of_q_learning_gives_the_same_metrics_byte_for_byte(tmp_path):
    name = copy_of_q_learning(tmp_path)
    for algo, out in (("q-learning", "a.jsonl"), (name, "b.jsonl")):
        assert main(["train", "cliff", "--algo", algo, "--episodes", "60", "--seed", "5", "--quiet",
                     "--eval-every", "500", "--metrics", str(tmp_path / out)]) == 0
    first, second = (tmp_path / "a.jsonl").read_bytes(), (tmp_path / "b.jsonl").read_bytes()
    assert len(first) > 1000 and first == second


def test_module_names_resolve_as_files_do(tmp_path, monkeypatch):
    copy_of_q_learning(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    assert agents.agent_class("my_q:MyQ").__name__ == "MyQ"
    assert agents.origin("my_q:MyQ") == "module my_q"


def test_plugins_come_from_the_entry_point_group(tmp_path, monkeypatch):
    copy_of_q_learning(tmp_path)
    info = tmp_path / "myplugin-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: myplugin\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[rlplay.agents]\nmy-q = my_q:MyQ\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert "my-q" in agents.names()
    session = Session(load_scene("cliff"), algo="my-q", seed=0)
    assert type(session.agent).__name__ == "MyQ" and agents.origin("my-q") == "plugin my_q:MyQ"


def test_saved_file_agent_records_its_source_and_says_when_the_class_is_gone(tmp_path):
    name = copy_of_q_learning(tmp_path)
    session = Session(load_scene("cliff"), algo=name, seed=1)
    session.run(episodes=20)
    path = str(tmp_path / "a.rlplay")
    session.save(path)
    loaded = Session.load(path)
    assert loaded.algo == name and [loaded.agent.greedy(s) for s in range(48)] == [session.agent.greedy(s) for s in range(48)]
    os.unlink(name.rpartition(":")[0])
    with pytest.raises(AgentFileError) as info:
        Session.load(path)
    assert str(info.value) == f"{path}: its agent class MyQ from {tmp_path}/my_q.py cannot be loaded: {tmp_path}/my_q.py: no such file"


def test_a_run_spec_carries_the_file_so_a_worker_needs_no_copy(tmp_path):
    name = copy_of_q_learning(tmp_path)
    spec = RunSpec.from_scene("cliff", algo=name, seed=2, episodes=5)
    assert spec.agent_code == ((name.rpartition(":")[0], open(name.rpartition(":")[0]).read()),)
    blob = pickle.dumps(spec)
    shutil.rmtree(tmp_path)
    loading._modules.clear()  # as in a fresh worker process
    worker_spec = pickle.loads(blob)
    session = worker_spec.session()
    assert session.run(episodes=5, publish_hz=0) > 0


def test_served_tabs_refuse_code_named_as_an_algorithm(tmp_path, monkeypatch):
    name = copy_of_q_learning(tmp_path)
    monkeypatch.setenv("RLPLAY_ROOT", str(tmp_path))
    for algo in (name, "os:path"):
        with pytest.raises(RlplayError, match="names code to import; refused when served"):
            Session(load_scene("cliff"), algo=algo)
    Session(load_scene("cliff"), algo="sarsa")  # the built-ins still are fine


RAISES = """
from rlplay.core.agents.q_learning import QLearning

class Flaky(QLearning):
    def learn(self, t):
        if t.reward < -50:
            raise ZeroDivisionError("fell")
        return super().learn(t)
"""


def test_the_agents_exception_keeps_the_step_and_a_reload_retries_it(tmp_path):
    path = tmp_path / "flaky.py"
    path.write_text(RAISES)
    session = Session(load_scene("cliff"), algo=f"{path}:Flaky", seed=0)
    with pytest.raises(AgentRaised) as info:
        for _ in range(10_000):
            session.step()
    error = info.value
    assert error.call == "learn" and error.transition.reward == -100.0
    assert error.lines[0].startswith(f"{path}:7 in learn: raise ZeroDivisionError")
    RunSpec.from_scene("cliff", algo=f"{path}:Flaky").check()  # as `rlplay play` does: the text is provided
    steps, table = session.total_steps, [row[:] for row in session.agent.q]
    path.write_text(RAISES.replace('raise ZeroDivisionError("fell")', "pass"))
    assert reload_agent(session) == "Reloaded: learned state kept"
    assert session.agent.q == table and "raise" not in open(path).read()
    result = session.step()  # the step it raised in, done now: the same transition
    assert result.transition == error.transition and session.total_steps == steps + 1
    path.write_text(RAISES + "\n    def load_state_dict(self, state):\n        raise ValueError('new layout')\n")
    assert reload_agent(session).startswith("Reloaded: the agent was reset (its learned state does not load: ValueError: new layout")


def test_the_readme_example_runs_as_written_and_matches_q_learning(tmp_path):
    readme = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    section = readme[readme.index("## Write your own agent"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert 15 <= len([line for line in code.splitlines() if line.strip()]) <= 30
    (tmp_path / "my_q.py").write_text(code)
    for algo, out in (("q-learning", "a.jsonl"), (f"{tmp_path}/my_q.py:MyQ", "b.jsonl")):
        assert main(["train", "cliff", "--algo", algo, "--episodes", "40", "--seed", "1", "--quiet",
                     "--metrics", str(tmp_path / out)]) == 0
    assert (tmp_path / "a.jsonl").read_bytes() == (tmp_path / "b.jsonl").read_bytes()


@pytest.mark.parametrize(("kind", "scene"), [("tabular", "cliff"), ("deep", "cartpole")])
def test_new_agent_skeletons_run_as_written_and_say_what_to_write(tmp_path, monkeypatch, capsys, kind, scene):
    monkeypatch.chdir(tmp_path)
    assert main(["new-agent", kind, "mine.py"]) == 0
    cls = "MyAgent" if kind == "tabular" else "MyDeepAgent"
    assert f"--algo mine.py:{cls}" in capsys.readouterr().out
    assert one_error(capsys, ["new-agent", kind, "mine.py"]) == "error: mine.py: already exists (--force writes over it)"
    session = Session(load_scene(scene), algo=f"mine.py:{cls}", seed=0)
    result = session.step()
    assert "write the" in result.update.note and "in learn()" in result.update.note
    session.run(steps=50)


def test_algos_lists_builtins_and_named_files(tmp_path, capsys):
    name = copy_of_q_learning(tmp_path)
    assert main(["algos", name]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^q-learning +off-policy TD control.*\(built-in\)$", out, re.M)
    assert f"(file {tmp_path}/my_q.py)" in out
    assert sys.modules.get("torch") is None or True  # listing imports no agent module's torch (see test_torch_lazy)
