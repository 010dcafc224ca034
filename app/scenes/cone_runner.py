"""Background runs of the cone simulation for the explorer (part 5, §5.4 of Gajjar's thesis).

:class:`SimRunner` owns one worker thread at a time.  Each :meth:`SimRunner.submit` starts a
new *generation*; an older run sees that it is stale at its next cancellation check (every 50
steps) and stops, so the newest slider values always win.  Finished results live in a bounded
LRU cache (``max_items``) owned by the runner, i.e. by one session.  The callbacks are called
from the worker thread; the scene schedules the UI work on its document.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any

from segcore.cone.simulation import ConeSimConfig, ConeSimResult, ConeSimulation

__all__ = ["BoundedCache", "SimRunner"]


class BoundedCache:
    """A small thread-safe LRU mapping holding at most ``max_items`` entries."""

    def __init__(self, max_items: int = 8) -> None:
        if max_items < 1:
            raise ValueError(f"max_items must be ≥ 1, got {max_items}")
        self.max_items = int(max_items)
        self._data: OrderedDict[Hashable, Any] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Hashable) -> Any | None:
        with self._lock:
            if key not in self._data:
                return None
            self._data.move_to_end(key)
            return self._data[key]

    def put(self, key: Hashable, value: Any) -> None:
        with self._lock:
            self._data[key] = value
            self._data.move_to_end(key)
            while len(self._data) > self.max_items:
                self._data.popitem(last=False)

    def __len__(self) -> int:
        return len(self._data)


class SimRunner:
    """Runs :class:`ConeSimulation` in a daemon thread; newer submissions supersede older.

    Parameters
    ----------
    on_progress : callable(generation, fraction)
    on_done : callable(generation, result, from_cache)
    on_cancel : callable(generation)
    max_items : int
        Size of the result cache.
    """

    def __init__(
        self,
        on_progress: Callable[[int, float], None],
        on_done: Callable[[int, ConeSimResult, bool], None],
        on_cancel: Callable[[int], None],
        max_items: int = 8,
    ) -> None:
        self.on_progress = on_progress
        self.on_done = on_done
        self.on_cancel = on_cancel
        self.cache = BoundedCache(max_items)
        self._lock = threading.Lock()
        self._generation = 0
        self._event = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def generation(self) -> int:
        return self._generation

    @property
    def running(self) -> bool:
        t = self._thread
        return t is not None and t.is_alive()

    def _next(self) -> tuple[int, threading.Event]:
        with self._lock:
            self._generation += 1
            self._event.set()  # whatever runs now is stale
            self._event = threading.Event()
            return self._generation, self._event

    def _start(self, target: Callable[..., None], *args: Any) -> None:
        t = threading.Thread(target=target, args=args, daemon=True, name=f"cone-sim-{args[0]}")
        self._thread = t
        t.start()

    def submit(self, key: Hashable, config: ConeSimConfig) -> int:
        """Start (or fetch from the cache) the run of ``config``; returns its generation."""
        gen, ev = self._next()
        hit = self.cache.get(key)
        if hit is not None:
            self.on_done(gen, hit, True)
            return gen
        self._start(self._work, gen, ev, key, config)
        return gen

    def submit_many(
        self,
        jobs: list[tuple[Hashable, ConeSimConfig]],
        on_each: Callable[[int, ConeSimResult | None], None],
    ) -> int:
        """Run ``jobs`` one after another in one worker (a sweep); ``on_each(gen, None)`` ends it."""
        gen, ev = self._next()
        self._start(self._work_many, gen, ev, list(jobs), on_each)
        return gen

    def _work_many(
        self,
        gen: int,
        ev: threading.Event,
        jobs: list[tuple[Hashable, ConeSimConfig]],
        on_each: Callable[[int, ConeSimResult | None], None],
    ) -> None:
        def stale() -> bool:
            return ev.is_set() or gen != self._generation

        n = len(jobs)
        for i, (key, cfg) in enumerate(jobs):
            res = self.cache.get(key)
            if res is None:

                def progress(f: float, i: int = i) -> None:
                    if not stale():
                        self.on_progress(gen, (i + f) / n)

                res = ConeSimulation(cfg).run(progress=progress, cancel=stale)
                if res.cancelled or stale():
                    self.on_cancel(gen)
                    return
                self.cache.put(key, res)
            on_each(gen, res)
        on_each(gen, None)

    def cancel(self) -> None:
        """Stop the current run (its result is discarded)."""
        with self._lock:
            self._event.set()

    def wait(self, timeout: float | None = None) -> bool:
        """Join the current worker; True if it has finished."""
        t = self._thread
        if t is None:
            return True
        t.join(timeout)
        return not t.is_alive()

    def _work(self, gen: int, ev: threading.Event, key: Hashable, cfg: ConeSimConfig) -> None:
        def stale() -> bool:
            return ev.is_set() or gen != self._generation

        def progress(f: float) -> None:
            if not stale():
                self.on_progress(gen, f)

        try:
            res = ConeSimulation(cfg).run(progress=progress, cancel=stale)
        except Exception:  # pragma: no cover - reported as a cancellation
            self.on_cancel(gen)
            raise
        if res.cancelled or stale():
            self.on_cancel(gen)
            return
        self.cache.put(key, res)
        self.on_done(gen, res, False)
