"""The server's garbage-collection policy (``app/heap.py``).

A built page's objects are frozen out of the collector's traversals; an ended session's
reference cycles are reclaimed by one deferred full collection.  Checked on the collector's
own behaviour: a reference cycle made before the freeze survives ``gc.collect()`` and dies
in the policy's full collection, when (and only when) the policy runs it.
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


def _sessions(monkeypatch, n: int, **settings: float) -> weakref.ref:
    """The policy's ``settings``; ``n`` open sessions, and one more whose frozen cycle dies
    only in a full collection."""
    for name, value in settings.items():
        monkeypatch.setattr(heap, name, value)
    for _ in range(n):
        heap.after_build()
    return _frozen_cycle()


def test_many_ended_sessions_are_collected_at_the_next_build(policy, monkeypatch) -> None:
    """With sessions open, the bound's collection waits for the next page build (whose
    visitor waits anyway), not for a moment of a step."""
    ref = _sessions(monkeypatch, 4, COLLECT_AFTER_ENDED=3)  # five open

    async def main() -> tuple[list[str], bool, bool]:
        said = [heap.session_ended() for _ in range(3)]
        await asyncio.sleep(0.2)  # steps go on: nothing collected meanwhile
        waited = ref() is not None and heap.stats()["due"] == 1.0
        return said, waited, heap.before_build()

    said, waited, ran = asyncio.run(main())
    assert said == ["later", "later", "due"]
    assert waited, "the due collection ran before a build"
    assert ran and ref() is None, "the build did not run the due collection"
    assert heap.stats()["open"] == 2 and heap.stats()["ended"] == 0
    assert heap.stats()["due"] == 0.0
    assert heap.before_build() is False  # nothing due any more


def test_a_build_with_nothing_due_collects_nothing(policy) -> None:
    heap.after_build()
    ref = _frozen_cycle()
    before = heap.stats()["collections"]
    assert heap.before_build() is False
    assert ref() is not None and heap.stats()["collections"] == before


def test_with_no_build_a_due_collection_runs_after_max_wait(policy, monkeypatch) -> None:
    ref = _sessions(monkeypatch, 2, COLLECT_AFTER_ENDED=2, MAX_WAIT_S=0.1)

    async def main() -> tuple[list[str], bool]:
        said = [heap.session_ended(), heap.session_ended()]
        alive = ref() is not None
        await asyncio.sleep(0.4)
        return said, alive

    assert asyncio.run(main()) == (["later", "due"], True)
    assert ref() is None


def test_the_last_session_ending_does_not_wait_for_max_wait(policy, monkeypatch) -> None:
    """A due collection waiting for MAX_WAIT_S runs COLLECT_DELAY_S after everyone left."""
    monkeypatch.setattr(heap, "COLLECT_AFTER_ENDED", 1)
    monkeypatch.setattr(heap, "MAX_WAIT_S", 60.0)
    monkeypatch.setattr(heap, "COLLECT_DELAY_S", 0.05)
    heap.after_build()
    ref = _frozen_cycle()  # two open

    async def main() -> list[str]:
        said = [heap.session_ended()]  # due, a check in 60 s
        said.append(heap.session_ended())  # the last: a check in 0.05 s instead
        await asyncio.sleep(0.4)
        return said

    assert asyncio.run(main()) == ["due", "scheduled"]
    assert ref() is None


def test_max_ended_sessions_are_collected_at_once(policy, monkeypatch) -> None:
    ref = _sessions(monkeypatch, 3, COLLECT_AFTER_ENDED=2, MAX_ENDED=3)

    async def main() -> list[str]:
        return [heap.session_ended() for _ in range(3)]

    assert asyncio.run(main()) == ["later", "due", "now"]
    assert ref() is None


def test_without_a_loop_the_bound_collects_at_once(policy, monkeypatch) -> None:
    ref = _sessions(monkeypatch, 4, COLLECT_AFTER_ENDED=3)  # five open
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
