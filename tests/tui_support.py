"""Helpers shared by the TUI tests (tests/test_tui_*.py): build an app on a bundled scene, wait."""

from __future__ import annotations

import time
from typing import Callable

import pytest

from rlplay.core.scenes import Scene, load_scene
from rlplay.core.session import Session


def make_app(scene: "str | Scene" = "gridworld", speed: float | None = None, **session_kwargs):
    """The app on a bundled scene, deterministic. ``speed`` (steps/s) for tests that type while
    training: flat out, the trainer keeps the process busy and the pilot waits ~1 s per key for idle."""
    from rlplay.tui.app import RlplayApp

    scene = load_scene(scene) if isinstance(scene, str) else scene
    return RlplayApp(Session(scene, **session_kwargs), deterministic=True, speed=speed)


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
