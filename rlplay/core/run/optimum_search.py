"""The exact optimum found on a thread of its own, beside training, never in front of it.

On a big world value iteration takes a while (a 120 × 120 maze: a fraction of a second, more on a
loaded machine, and the model is built in Python first); training and hand steps must not wait
for it. The search reads only what never changes (the world's model, its start, the scene), hands
what it found to the session with :meth:`Session.offer_optimum` (the next snapshot shows it) and
then calls ``on_found`` (to publish a paused session's snapshot). A new search or :meth:`cancel`
stops the one before at its next sweep.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Callable

if TYPE_CHECKING:
    from rlplay.core.run.session import Session


class OptimumSearch:
    def __init__(self) -> None:
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._searching = threading.Event()

    def start(self, session: "Session", gamma: float | None, on_found: Callable[["Session"], None],
              pace: Callable[[Callable[[], bool]], Callable[[], bool]] = lambda stop: stop) -> None:
        """Find ``session``'s optimum for ``gamma`` (None: its agent's γ now). ``pace`` wraps the
        stop check made at every sweep (the engine's ``fair``: a nap now and then for the UI thread)."""
        self.cancel()
        stop = self._stop = threading.Event()
        searching = self._searching = threading.Event()
        searching.set()

        def search() -> None:
            try:
                found = session.optimum(pace(stop.is_set), gamma=gamma)
            finally:
                searching.clear()  # before on_found: the snapshot it publishes says "found"
            if found is not None and not stop.is_set():
                session.offer_optimum(found)
                on_found(session)

        thread = threading.Thread(target=search, name="optimum", daemon=True)
        thread.start()
        self._thread = thread  # only once started: wait() from another thread may join it at once

    @property
    def busy(self) -> bool:
        """True while a search runs (the status bar says so)."""
        return self._searching.is_set() and not self._stop.is_set()

    def cancel(self) -> None:
        self._stop.set()

    def wait(self, timeout: float | None = None) -> bool:
        """Until the search is over (tests and benchmarks; never the UI thread); False: still running."""
        thread = self._thread  # one read: a new search may replace it meanwhile
        if thread is not None:
            thread.join(timeout)
        return thread is None or not thread.is_alive()
