"""Background workers shared by the explorer's long-running scenes.

A :class:`BackgroundRunner` owns one daemon worker thread at a time.  Every new submission
starts a *generation* and marks the previous run stale, so the newest slider value always
wins; finished results live in a :class:`BoundedCache` owned by the runner, i.e. by one
session (no module-level state).  Callbacks are called from the worker thread; the scenes
schedule their UI work on their own document.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any

__all__ = ["BoundedCache", "BackgroundRunner"]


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


class BackgroundRunner:
    """Generations, cancellation, a result cache and one worker thread.

    Parameters
    ----------
    on_progress : callable(generation, fraction)
    on_done : callable(generation, result, from_cache)
    on_cancel : callable(generation)
    max_items : int
        Size of the result cache.
    """

    thread_name = "job"

    def __init__(
        self,
        on_progress: Callable[[int, float], None],
        on_done: Callable[[int, Any, bool], None],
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
        """Start a new generation; whatever runs now becomes stale."""
        with self._lock:
            self._generation += 1
            self._event.set()
            self._event = threading.Event()
            return self._generation, self._event

    def _is_stale(self, gen: int, ev: threading.Event) -> bool:
        return ev.is_set() or gen != self._generation

    def _start(self, target: Callable[..., None], *args: Any) -> None:
        t = threading.Thread(
            target=target, args=args, daemon=True, name=f"{self.thread_name}-{args[0]}"
        )
        self._thread = t
        t.start()

    def _submit(self, key: Hashable, *args: Any) -> int:
        """New generation; the cached result of ``key`` or a worker ``self._work(gen, ev, key, *args)``."""
        gen, ev = self._next()
        hit = self.cache.get(key)
        if hit is not None:
            self.on_done(gen, hit, True)
            return gen
        self._start(self._work, gen, ev, key, *args)  # type: ignore[attr-defined]
        return gen

    def cancel(self) -> None:
        """Stop the current run (its result is discarded)."""
        with self._lock:
            self._event.set()

    def wait(self, timeout: float | None = None) -> bool:
        """Join the current worker; True when it has finished."""
        t = self._thread
        if t is None:
            return True
        t.join(timeout)
        return not t.is_alive()
