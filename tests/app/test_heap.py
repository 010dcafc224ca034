"""The server's garbage-collection policy (``app/heap.py``).

A built page's objects are frozen out of the collector's traversals; an ended session's
reference cycles are reclaimed by one deferred full collection.  Checked on the collector's
own behaviour: a reference cycle made before the freeze survives ``gc.collect()`` and dies
in the policy's full collection.
"""

from __future__ import annotations

import asyncio
import gc
import weakref

import pytest

from app import heap, serving


class _Node:
    """An object in a reference cycle (only the cyclic collector frees it)."""

    def __init__(self) -> None:
        self.me = self


@pytest.fixture
def policy():
    heap.uninstall()
    heap.install()
    yield
    heap.uninstall()


def _frozen_cycle() -> weakref.ref:
    node = _Node()
    ref = weakref.ref(node)
    heap.after_build()  # the "page" (the cycle) is frozen while alive
    del node
    return ref


def test_a_frozen_cycle_survives_collections_until_the_policy_collects(policy) -> None:
    ref = _frozen_cycle()
    assert gc.get_freeze_count() > 0
    gc.collect()
    assert ref() is not None, "frozen objects were traversed by a collection"
    heap.collect_now()
    assert ref() is None, "the policy's full collection left a dead cycle"
    assert gc.get_freeze_count() > 0  # the survivors are frozen again
    assert heap.stats()["collections"] >= 1


def test_the_last_session_ending_schedules_the_collection(policy, monkeypatch) -> None:
    monkeypatch.setattr(heap, "COLLECT_DELAY_S", 0.05)
    heap.after_build()  # a second open session
    ref = _frozen_cycle()
    before = heap.stats()["collections"]

    async def main() -> list[str]:
        said = [heap.session_ended(), heap.session_ended()]
        assert ref() is not None  # nothing collected on the spot
        await asyncio.sleep(0.3)
        return said

    assert asyncio.run(main()) == ["later", "scheduled"]
    assert heap.stats()["collections"] == before + 1
    assert ref() is None


def test_a_session_opening_in_the_delay_cancels_it(policy, monkeypatch) -> None:
    monkeypatch.setattr(heap, "COLLECT_DELAY_S", 0.05)
    ref = _frozen_cycle()
    before = heap.stats()["collections"]

    async def main() -> str:
        said = heap.session_ended()
        heap.after_build()  # somebody arrives before the collection
        await asyncio.sleep(0.3)
        return said

    assert asyncio.run(main()) == "scheduled"
    assert heap.stats()["collections"] == before
    assert ref() is not None


def test_many_ended_sessions_are_collected_with_sessions_open(policy, monkeypatch) -> None:
    monkeypatch.setattr(heap, "COLLECT_AFTER_ENDED", 3)
    for _ in range(4):
        heap.after_build()
    ref = _frozen_cycle()  # five open
    assert [heap.session_ended() for _ in range(3)] == ["later", "later", "now"]
    assert ref() is None
    assert heap.stats()["open"] == 2 and heap.stats()["ended"] == 0


def test_off_the_policy_does_nothing() -> None:
    heap.uninstall()
    assert gc.get_freeze_count() == 0
    node = _Node()
    ref = weakref.ref(node)
    heap.after_build()
    assert gc.get_freeze_count() == 0
    del node
    gc.collect()
    assert ref() is None
    assert heap.session_ended() == "later"


def test_session_ended_without_a_loop_schedules_nothing(policy) -> None:
    heap.after_build()
    assert heap.session_ended() == "later"


def test_uninstall_gives_the_frozen_objects_back(policy) -> None:
    ref = _frozen_cycle()
    heap.uninstall()
    assert gc.get_freeze_count() == 0 and not heap.active()
    gc.collect()
    assert ref() is None


def test_the_server_setup_installs_it() -> None:
    serving.uninstall()
    try:
        serving.install()
        assert heap.active()
    finally:
        serving.uninstall()
    assert not heap.active() and gc.get_freeze_count() == 0
