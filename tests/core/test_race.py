"""Races in the core and `rlplay race --headless`: each run is `rlplay train`'s, hand steps, settings, closing."""

from __future__ import annotations

import os

import pytest
from proc_support import workers
from tui_support import grid_scene

from rlplay.cli import main
from rlplay.core.errors import RlplayError
from rlplay.core.race.contestants import against, contestants, race_seeds
from rlplay.core.race.runner import Race
from rlplay.core.run.session import Session
from rlplay.core.sweep.grid import SweepSpec


def test_every_run_of_a_race_writes_the_metrics_rlplay_train_writes(tmp_path, capsys):
    # Evaluations while training too, so their lines (and where they fall) are compared as well.
    flags = ["--episodes", "60", "--eval-every", "700"]
    assert main(["race", "cliff", "--algos", "sarsa,q-learning", "--seeds", "0-2", "--headless",
                 "--metrics", str(tmp_path / "race"), "--workers", "2", *flags]) == 0
    out = capsys.readouterr()
    table = out.out
    assert "sarsa" in table and "q-learning" in table and "return (last 100)" in table
    assert "6/6" in out.err and "steps" in out.err  # the progress bar, on stderr: every run done
    for algo, seed in (("sarsa", 2), ("q-learning", 1)):
        train = tmp_path / f"{algo}-{seed}.jsonl"
        assert main(["train", "cliff", "--algo", algo, "--seed", str(seed), "--metrics", str(train), "--quiet", *flags]) == 0
        raced = (tmp_path / "race" / f"{algo}__seed={seed}.jsonl").read_bytes()
        assert b'"eval"' in raced
        assert raced == train.read_bytes()
    capsys.readouterr()


@pytest.mark.parametrize("argv, message", [
    (["--algos", "sarsa"], "two contestants"),
    (["--algos", "sarsa,q-learning", "--seeds", "0"], "--seeds"),
    (["--algos", "sarsa,nope"], "unknown algorithm"),
    (["--algos", "sarsa,q-learning", "--set", "alpha=3"], "--set alpha"),
])
def test_bad_race_flags_are_one_line_and_exit_2(argv, message, capsys):
    assert main(["race", "cliff", "--headless", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_seeds_are_a_count_or_a_list():
    assert race_seeds("3") == (0, 1, 2)
    assert race_seeds("0-2,7") == (0, 1, 2, 7)
    with pytest.raises(RlplayError):
        race_seeds("0")


def test_hand_steps_settings_and_closing():
    field = contestants(SweepSpec.from_scene(grid_scene(), algos=("q-learning", "sarsa"), seeds=(0, 1, 2)))
    race = Race(field, workers=2)
    try:
        # Before a worker's first word (nothing taken in yet): the untrained model at its start, as
        # that first word shows it, not a world with no agent on it.
        before = race.view(1)[1]
        race.settle()
        first = race.view(1)[1]
        assert before["obs"] == first["obs"] == race.models[1].obs and before["trail"] == first["trail"]
        assert (before["view"].values == first["view"].values).all()
        race.hand("episode")
        race.settle()
        assert [s.episodes for s in race.states] == [1] * 6
        # The same seed, the same hand episode, as a session stepped here by hand.
        alone = Session(grid_scene(), algo="sarsa", seed=1)
        alone.run(episodes=1, publish_hz=0)
        assert race.runs_of(1)[1].steps == alone.total_steps
        assert race.view(1)[1]["view"].values.shape == (alone.world.n_states,)
        race.set_hyperparameter(1, "epsilon", 0.3)
        race.hand("step")
        race.settle()
        assert all(r.hyperparameters["epsilon"] == 0.3 for r in race.runs_of(1))
        assert all(r.hyperparameters["epsilon"] == 0.1 for r in race.runs_of(0))
        assert race.markers(1) and race.markers(1)[-1][1] == "epsilon=0.3"
        assert race.markers(0) == ()
        race.watch(1, 2)
        race.settle()
        assert race.view(1)[0] == 2
        assert race.curve(0) is not None and race.row(1).episodes == (1, 1)
        started = workers(os.getpid())
        assert len(started) == 2
    finally:
        race.close()
    assert race.alive() == []
    assert not set(started) & set(workers(os.getpid()))


def test_the_playgrounds_race_is_the_agent_as_it_is_against_the_choice():
    session = Session(grid_scene(), seed=0)
    session.set_hyperparameter("epsilon", 0.2)
    session.publish()
    mine, theirs = against(session, "sarsa", "alpha=0.25", "3")
    assert mine.name == "q-learning (yours)" and theirs.name == "sarsa alpha=0.25"
    assert mine.seeds == theirs.seeds == (0, 1, 2)
    assert mine.runs[0].session().agent.config.epsilon == 0.2
    opponent = theirs.runs[0].session().agent.config
    assert (opponent.epsilon, opponent.alpha) == (0.2, 0.25)  # the settings it shares, then the typed ones
    with pytest.raises(RlplayError, match="difference"):
        against(session, "q-learning", "", "3")
    with pytest.raises(RlplayError, match="alpha"):
        against(session, "sarsa", "alpha=7", "3")


def test_the_worker_is_niced_only_where_autogroup_applies_to_it():
    from rlplay.core.race.processes import in_root_cpu_cgroup

    v1_root = "9:name=systemd:/\n4:memory:/box/1\n2:cpuacct:/\n1:cpu:/\n0::/\n"
    assert in_root_cpu_cgroup(v1_root)  # memory's cgroup is not the CPU's: it does not count
    assert not in_root_cpu_cgroup("3:cpu,cpuacct:/docker/abc\n0::/\n")  # a container's CPU cgroup
    assert in_root_cpu_cgroup("0::/\n")  # cgroup v2 alone, the root
    assert not in_root_cpu_cgroup("0::/user.slice/user-1000.slice/session-2.scope\n")
    assert not in_root_cpu_cgroup("")  # nothing known: not niced
