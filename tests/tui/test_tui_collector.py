"""The UI process's garbage collector kept out of the frames' way (rlplay.tui.collector): the app's
long-lived objects frozen, the young collected less often, a replaced screen's garbage collected
before a freeze, and the process's collector as it was once the app is gone."""

from __future__ import annotations

import gc
import weakref

from tui_support import make_app, sync, wait_for, wait_for_session

from rlplay.tui.collector import YOUNG, Collector

SIZE = (120, 36)


class Cycle:
    me: "Cycle"


def dropped_cycle() -> weakref.ref:
    """A reference cycle nothing else reaches: only a collection frees it."""
    garbage = Cycle()
    garbage.me = garbage
    return weakref.ref(garbage)


@sync
async def test_the_app_freezes_its_objects_collects_the_young_less_often_and_undoes_it_when_gone():
    before = gc.get_threshold()
    assert gc.get_freeze_count() == 0
    app = make_app("cliff")
    async with app.run_test(size=SIZE) as pilot:
        await app.settle()
        await wait_for(pilot, lambda: gc.get_freeze_count() > 0)
        assert gc.get_threshold()[0] == YOUNG
        assert gc.get_freeze_count() > 20_000  # the app's widgets, styles and caches, out of every collection
        frozen = gc.get_freeze_count()
        app.switch_algorithm("sarsa")  # a new session: the main screen composed again, its objects frozen too
        await wait_for_session(pilot, lambda s: s.algo == "sarsa")
        await wait_for(pilot, lambda: gc.get_freeze_count() > frozen)
    assert gc.get_threshold() == before
    assert gc.get_freeze_count() == 0


def test_a_settle_after_a_change_collects_the_garbage_first_and_release_unfreezes():
    collector = Collector()
    try:
        kept, collected = dropped_cycle(), None
        collector.settle()  # the first frame: nothing collected first, so the cycle is frozen
        collected = dropped_cycle()
        collector.settle(collect=True)  # a new session: collected, then frozen
        assert collected() is None
        gc.collect()
        assert kept() is not None  # frozen: no collection looks at it
    finally:
        collector.release()
    gc.collect()
    assert kept() is None
    assert gc.get_freeze_count() == 0
