"""The public API: the README's notebook examples run as they are written, and the API's runs
are the CLI's runs (the same seed, the same metrics)."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import pytest
from cli_support import rlplay, summary

from rlplay import api

README = Path(__file__).resolve().parents[2] / "README.md"


def readme_examples() -> list[str]:
    section = README.read_text().split("## Python API", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, re.S)


@pytest.mark.parametrize("index", range(3))
def test_the_readme_examples_run(index, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    examples = readme_examples()
    assert len(examples) == 3
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(examples[index], f"README.md python example {index + 1}", "exec"), {})
    lines = printed.getvalue().splitlines()
    if index == 0:
        episodes, score = lines[0].split()
        assert episodes == "200" and float(score) == -13.0  # q-learning's greedy path along the cliff
        assert lines[1] == "200 5"
    elif index == 1:
        assert lines == ["[-4.0, -4.0, -4.0]"]
    else:
        assert [line.split()[:2] for line in lines] == [["sarsa", "3"], ["q-learning", "3"]]


def test_a_run_is_the_train_run_with_the_same_seed(tmp_path):
    run = api.Run("cliff", algo="q-learning", settings={"alpha": 0.5}, seed=4)
    ours = run.train(episodes=30)
    path = tmp_path / "m.jsonl"
    theirs = summary(rlplay("train", "cliff", "--algo", "q-learning", "--alpha", "0.5", "--seed", "4", "--episodes", "30",
                            "--metrics", str(path), "--json", "--quiet"))
    assert run.metrics() == [json.loads(line) for line in path.read_text().splitlines() if '"eval"' not in line]
    assert ours["eval_mean_return"] == theirs["eval_mean_return"]
    frame = run.metrics_frame()
    assert list(frame["return"]) == [r["return"] for r in run.metrics()]
