"""Ctrl-C for the commands that run many runs (sweep, tune): once stops cleanly, twice aborts."""

from __future__ import annotations

import signal
import sys
import threading
from typing import Any, Callable


def run_stoppable(body: Callable[[Any, threading.Event], int], args: Any, kept: str) -> int:
    """``body(args, stop)``: the first Ctrl-C sets ``stop``; a second kills the workers at once (exit 130).
    ``kept``: what the abort message says is kept ("finished runs")."""
    stop = threading.Event()
    previous = signal.getsignal(signal.SIGINT)

    def on_sigint(signum, frame):
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set()

    signal.signal(signal.SIGINT, on_sigint)
    try:
        return body(args, stop)
    except KeyboardInterrupt:
        print(f"aborted: the runs in flight were killed; {kept} are kept", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGINT, previous)
