"""Watchable by default: `rlplay play` starts a small world at a pace a person can follow, says
how to go faster, and `--speed`, `+`, `*` and the tests' flat out still get what they ask for."""

from __future__ import annotations

import subprocess
import sys
import time

from tui_support import sync, wait_for

from rlplay.cli.parser import build_parser
from rlplay.core.run.session import Session
from rlplay.core.world.mazes import open_maze_scene
from rlplay.core.world.scenes import bundled_names, load_scene
from rlplay.tui.app import RlplayApp
from rlplay.tui.pace import CARTPOLE_PACE, SPEEDS, default_speed, starting_speed


def test_the_pace_grows_with_the_world_and_each_is_on_the_ladder():
    paces = {name: default_speed(load_scene(name)) for name in bundled_names()}
    assert all(pace in SPEEDS for pace in paces.values()), paces
    assert paces["gridworld"] == 50 and paces["cliff"] == 100 and paces["maze"] == 300  # 24, 48, 171 cells
    assert paces["frozenlake"] <= paces["frozenlake8x8"]
    assert paces["cartpole"] == paces["cartpole-ppo"] == CARTPOLE_PACE
    assert paces["blackjack"] is None and paces["mountain-car"] is None  # thousands of episodes: flat out
    assert default_speed(open_maze_scene(120)) is None  # nobody follows 14,400 cells


def test_speed_flag_given_or_not():
    parse = build_parser().parse_args
    cliff = load_scene("cliff")
    assert starting_speed(parse(["play", "cliff"]), cliff) == 100
    assert starting_speed(parse(["play", "cliff", "--speed", "max"]), cliff) is None
    assert starting_speed(parse(["play", "cliff", "--speed", "7.5"]), cliff) == 7.5


def test_a_bad_speed_is_one_error_line_and_exit_2():
    done = subprocess.run([sys.executable, "-m", "rlplay", "play", "--speed", "fast"], capture_output=True,
                          text=True, timeout=60, stdin=subprocess.DEVNULL)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines()[-1] == (
        "rlplay play: error: argument --speed: 'fast': expected steps per second (a number over 0) or max")


@sync
async def test_first_space_trains_at_the_pace_and_plus_and_star_go_faster():
    scene = load_scene("gridworld")
    app = RlplayApp(Session(scene), deterministic=True, speed=default_speed(scene))
    async with app.run_test(size=(120, 36)) as pilot:
        await app.settle()
        started = time.monotonic()
        await pilot.press("space")
        await wait_for(pilot, lambda: app.session.snapshot.episodes >= 1)  # an episode is seen
        await pilot.pause(0.5)
        steps, elapsed = app.session.snapshot.steps, time.monotonic() - started
        # Paced (flat out is thousands a second): a load only slows it, and a late step is made up
        # within a quarter second.
        assert steps <= 50 * (elapsed + 0.25) + 5
        status = app.screen.query_one("#status")
        text = status.render().plain
        assert "speed 50/s  + faster  * max" in text
        await pilot.press("plus")
        assert app.speed == 100
        await pilot.press("asterisk")
        assert app.speed is None and "speed max" in status.render().plain and "+ faster" not in status.render().plain
        await pilot.press("minus")
        assert app.speed == 10_000
        await pilot.press("space")
