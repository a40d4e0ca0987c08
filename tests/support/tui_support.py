"""Helpers shared by the TUI tests (tests/tui/): build an app on a bundled scene, wait, and read
the worker's session: what its snapshot says once it is idle (:func:`idle_snapshot`), or, where a
test needs more than a snapshot holds, its own attributes (:func:`inspect`, the test-only command)."""

from __future__ import annotations

import pickle
import time
from typing import Callable

import pytest

from rlplay.core.run.session import Session
from rlplay.core.world.scenes import Scene, load_scene, parse_scene

# The bundled grid world, pinned: the bundled presets change as agents are tuned, and the TUI
# tests are of the app, not of a preset. ``grid_scene(eval_every=100)`` adds [train] settings.
GRID = '''
title = "Grid world"
description = "A small room with a few walls and a hole."
seed = 0
max_steps = 100

[env]
kind = "grid"
step_reward = -1.0
map = """
S..#..
.#...#
.#.H..
...#.G
"""

[env.legend]
H = { type = "hole", reward = -10 }

[agent]
algo = "q-learning"
alpha = 0.5
gamma = 0.95
epsilon = 0.1

[train]
solved = -8.0
'''


# Blackjack pinned, for the same reason: Monte Carlo ES with exploring starts, the book's rules.
BLACKJACK = parse_scene('''
title = "Blackjack"
description = "Sutton & Barto, Example 5.3."
seed = 0

[env]
kind = "gym"
id = "Blackjack-v1"

[env.kwargs]
sab = true

[agent]
algo = "monte-carlo"
epsilon = 0.0
exploring_starts = true
''', source="test", name="blackjack-test")


def grid_scene(**train) -> Scene:
    lines = "".join(f"{k} = {str(v).lower() if isinstance(v, bool) else v}\n" for k, v in train.items())
    return parse_scene(GRID + lines, source="test", name="grid-test")


def make_app(scene: "str | Scene" = "gridworld", speed: float | None = None, **session_kwargs):
    """The app on a bundled scene, deterministic. ``speed`` (steps/s) for tests that type while
    training: flat out, the trainer keeps the process busy and the pilot waits ~1 s per key for idle."""
    from rlplay.tui.app import RlplayApp

    scene = load_scene(scene) if isinstance(scene, str) else scene
    return RlplayApp(Session(scene, **session_kwargs), deterministic=True, speed=speed)


async def pressed(pilot, *keys: str) -> None:
    """With the worker's first session there, press each key, every job it queued done and drawn."""
    app = pilot.app
    await app.settle()
    for key in keys:
        await pilot.press(key)
        await app.settle()
    await pilot.pause()


async def wait_for(pilot, condition: Callable[[], bool], timeout: float = 10.0) -> None:
    """Let the app run until ``condition()`` holds; fail the test if it never does."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout}s waiting for {condition.__doc__ or condition}")
        await pilot.pause(0.02)


def sync(test):
    """Run an async test body with asyncio.run (no pytest-asyncio needed); fixtures still arrive."""
    import asyncio
    import functools

    @functools.wraps(test)
    def run(*args, **kwargs):
        return asyncio.run(test(*args, **kwargs))

    return run


async def wait_for_session(pilot, check: Callable[[object], bool]) -> None:
    """Wait until the engine has a session passing ``check`` and the screen is rebuilt for it."""
    app = pilot.app
    await app.settle()
    await wait_for(pilot, lambda: check(app.session) and app.shown_session is app.session)


async def idle_snapshot(app):
    """The snapshot the app holds once the worker has done every job asked for and sent what it left."""
    await app.settle()
    return app.session.snapshot


async def inspect(app, *paths: str):
    """The worker's own session at ``paths`` ("agent.q", "stats.last", "id(agent)"), once every job
    asked for before is done (the test-only "inspect" command; never while training runs on)."""
    from rlplay.core.run.jobs import Job

    assert not app.engine.training, "inspect waits behind the training job: pause first"
    job = app.engine.submit(Job("call", command="inspect", args=paths))
    await app.settle()
    if job.failed or not isinstance(job.result, bytes):  # say why: the worker's error is a notification, or it is gone
        said = [f"{n.title}: {n.message}" for n in app._notifications]
        alive = getattr(app.engine, "_alive", None)
        pytest.fail(f"inspect {paths} failed: {job.result!r}; worker alive: {alive}; notifications: {said}")
    values = pickle.loads(job.result)
    return values[0] if len(paths) == 1 else values
