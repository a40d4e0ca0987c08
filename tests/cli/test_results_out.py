"""Results that leave the terminal, read back by their own tools: TensorBoard's event reader,
the figure's file format, the asciinema v2 cast and the GIF (Pillow)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from cli_support import assert_one_line_error, rlplay, summary
from PIL import Image
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from rlplay.core.run.session import Session
from rlplay.core.sweep.stats import binned_returns, iqm, iqm_band


def scalars(folder: Path) -> dict[str, list[tuple[int, float]]]:
    events = EventAccumulator(str(folder))
    events.Reload()
    return {tag: [(e.step, e.value) for e in events.Scalars(tag)] for tag in events.Tags()["scalars"]}


def test_train_logs_every_episode_and_evaluation_for_tensorboard(tmp_path):
    done = rlplay("train", "cliff", "--algo", "q-learning", "--episodes", "40", "--eval-every", "300", "--seed", "3",
                  "--alpha", "0.5", "--metrics", str(tmp_path / "m.jsonl"), "--tensorboard", str(tmp_path / "tb"),
                  "--json", "--quiet")
    summary(done)
    runs = [p.name for p in (tmp_path / "tb").iterdir()]
    assert runs == ["q-learning,alpha=0.5,seed=3"]
    logged = scalars(tmp_path / "tb" / runs[0])
    rows = [json.loads(line) for line in (tmp_path / "m.jsonl").read_text().splitlines()]
    episodes = [r for r in rows if "eval" not in r]
    evals = [r for r in rows if "eval" in r]
    assert len(episodes) == 40 and evals
    assert logged["episode/return"] == [(r["steps"], pytest.approx(r["return"])) for r in episodes]
    assert logged["episode/length"] == [(r["steps"], r["length"]) for r in episodes]
    assert [s for s, _ in logged["eval/mean_return"]] == [r["steps"] for r in evals]
    assert [v for _, v in logged["eval/mean_return"]] == pytest.approx([r["mean_return"] for r in evals])


def test_a_sweep_logs_each_run_and_draws_its_figure(tmp_path):
    out, board, figure = tmp_path / "sw", tmp_path / "tb", tmp_path / "curves.png"
    done = rlplay("sweep", "cliff", "--algo", "sarsa,q-learning", "--seeds", "0-2", "--episodes", "30",
                  "--eval-every", "400", "--workers", "2", "--out", str(out), "--tensorboard", str(board),
                  "--plot", str(figure), "--quiet", "--json", timeout=120)
    assert done.returncode == 0, done.stderr
    names = sorted(p.name for p in board.iterdir())
    assert names == [f"{a},seed={s}" for a in ("q-learning", "sarsa") for s in range(3)]
    metrics = (out / "metrics" / "sarsa__seed=1.jsonl").read_text().splitlines()
    returns = [json.loads(line)["return"] for line in metrics if "eval" not in line]
    assert [v for _, v in scalars(board / "sarsa,seed=1")["episode/return"]] == pytest.approx(returns)
    with Image.open(figure) as image:
        assert image.format == "PNG" and image.size[0] > 800
    svg = tmp_path / "curves.svg"
    done = rlplay("plot", str(out), "--out", str(svg), "--x", "episodes", "--smooth", "5")
    assert done.returncode == 0, done.stderr
    text = svg.read_text()
    for words in ("episodes", "sarsa (3 seeds)", "q-learning (3 seeds)", "optimum", "solved"):
        assert words in text, words


def test_the_figure_s_band_is_the_sweep_table_s_iqm_and_interval(tmp_path):
    texts = []
    for seed in range(4):
        path = tmp_path / f"{seed}.jsonl"
        summary(rlplay("train", "cliff", "--episodes", "20", "--seed", str(seed), "--metrics", str(path), "--json", "--quiet"))
        texts.append(path.read_text())
    ends, grid = binned_returns(texts, points=10)
    centre, low, high = iqm_band(grid)
    assert grid.shape == (4, 10)
    assert centre == pytest.approx([iqm(list(column)) for column in grid.T])
    assert np.all(low <= centre + 1e-9) and np.all(centre <= high + 1e-9)


@pytest.mark.parametrize("args,words", [
    (["--out", "x.jpg"], ["--out x.jpg", ".png"]),
    (["--out", "f.png", "--smooth", "0"], ["--smooth"]),
])
def test_plot_refuses_bad_input_in_one_line(tmp_path, args, words):
    summary(rlplay("train", "cliff", "--episodes", "5", "--metrics", str(tmp_path / "m.jsonl"), "--json", "--quiet"))
    assert_one_line_error(rlplay("plot", str(tmp_path / "m.jsonl"), *args), *words)
    assert_one_line_error(rlplay("plot", str(tmp_path / "nothing"), "--out", "f.png"), "no such file")


def test_record_writes_the_greedy_episodes_as_a_cast_and_a_gif(tmp_path):
    agent = tmp_path / "a.rlplay"
    summary(rlplay("train", "cliff", "--algo", "q-learning", "--episodes", "300", "--save", str(agent), "--json", "--quiet"))
    cast = tmp_path / "run.cast"
    done = rlplay("record", "--load", str(agent), "--episodes", "2", "--out", str(cast), "--size", "60x14")
    assert done.returncode == 0, done.stderr
    header, *events = [json.loads(line) for line in cast.read_text().splitlines()]
    assert (header["version"], header["width"], header["height"]) == (2, 60, 14)
    times = [e[0] for e in events]
    assert times == sorted(times) and all(e[1] == "o" for e in events)
    expected = Session.load(str(agent)).evaluate(2)  # the same episodes `rlplay eval` plays
    assert f"returns {expected[0]:g}, {expected[1]:g}" in done.stdout
    frames = [e[2] for e in events if e[2].startswith("\x1b[H")]
    assert "episode 2 · step 0 " in frames[-round(-expected[1]) - 1]
    assert "episode 2" in frames[-1] and f"return {expected[1]:g}" in frames[-1]
    assert "G" in frames[0] and "C" in frames[0]  # the world, as the playground draws it
    gif = tmp_path / "run.gif"
    assert rlplay("record", "--load", str(agent), "--episodes", "2", "--out", str(gif), "--size", "60x14").returncode == 0
    with Image.open(gif) as image:
        assert image.format == "GIF" and image.n_frames == len(frames)
    assert_one_line_error(rlplay("record", "--load", str(agent), "--out", str(tmp_path / "x.mp4")), "--out", ".cast")
