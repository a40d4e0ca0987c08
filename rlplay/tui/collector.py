"""The UI process's garbage collector, kept out of the frames' way.

A Textual app holds some 300,000 objects that live as long as it does (its widgets, styles and
caches, the session's proxy), and a frame makes tens of thousands of short-lived ones. With
Python's defaults the collector ran about 150 times a second while training, and every second or
so a full collection walked them all: 130 ms on a 120 × 120 maze here, the longest gaps between
redraws (benchmarks/ui_gaps.py shows what fills each gap). Freezing what lives for
good moves it out of every collection, and collecting the young less often costs little memory:
what a frame makes is freed by reference counting, not by the collector.
"""

from __future__ import annotations

import gc

YOUNG = 20_000  # new objects (net) between two young collections; Python's default is 700
OLDER = 20  # young collections between two of the middle generation's, and so on up (default 10)


class Collector:
    """``settle()`` once the app's long-lived objects exist; ``release()`` when the app is gone
    (a test process goes on with its usual collector and nothing kept frozen)."""

    def __init__(self) -> None:
        self._before: tuple[int, int, int] | None = None

    def settle(self, collect: bool = False) -> None:
        """Freeze what exists now. ``collect``: first collect what is garbage (a new session: the
        screen it replaces), which would otherwise stay frozen for good; only what is new since
        the last freeze is looked at."""
        if self._before is None:
            self._before = gc.get_threshold()
            gc.set_threshold(YOUNG, OLDER, OLDER)
        if collect and gc.isenabled():
            gc.collect()
        gc.freeze()
        if not gc.isenabled():  # off for the start-up (rlplay.cli.main)
            gc.enable()

    def release(self) -> None:
        if self._before is not None:
            gc.unfreeze()
            gc.set_threshold(*self._before)
            self._before = None
