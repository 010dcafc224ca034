"""Background runs of the explorer's long-running scenes, on the server-wide worker pool.

A :class:`BackgroundRunner` belongs to one scene of one session.  Every new submission starts
a *generation* and cancels the previous run (queued or computing), so the newest slider value
always wins; the work itself goes to the bounded :class:`app.pool.WorkerPool` shared by all
sessions, which reports the queue position and cancels the session's runs when the session
ends.  Finished results live in a :class:`BoundedCache` owned by the runner, i.e. by one
session (no module-level state).  Callbacks are called from a worker thread; the scenes
schedule their UI work on their own document.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any

from ..pool import RunCancelled, Ticket, WorkerPool, get_pool, session_owner

__all__ = ["BoundedCache", "BackgroundRunner", "PROGRESS_INTERVAL_S"]

#: Seconds between two progress reports to the UI (the solvers may call more often: every
#: call is a cancellation check, only some are forwarded to the session's document).
PROGRESS_INTERVAL_S = 0.1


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
    """Generations, cancellation, a result cache and runs on the shared worker pool.

    Parameters
    ----------
    on_progress : callable(generation, fraction)
    on_done : callable(generation, result, from_cache)
    on_cancel : callable(generation)
    max_items : int
        Size of the result cache.
    pool : WorkerPool, optional
        Where the runs go (default: the server-wide :func:`app.pool.get_pool`).

    ``on_queue(generation, n_ahead)`` (an attribute, None by default) is told the queue
    position of a waiting run, and ``n_ahead=None`` when it starts computing.
    """

    thread_name = "job"

    def __init__(
        self,
        on_progress: Callable[[int, float], None],
        on_done: Callable[[int, Any, bool], None],
        on_cancel: Callable[[int], None],
        max_items: int = 8,
        pool: WorkerPool | None = None,
    ) -> None:
        self.on_progress = on_progress
        self.on_done = on_done
        self.on_cancel = on_cancel
        self.on_queue: Callable[[int, int | None], None] | None = None
        self.cache = BoundedCache(max_items)
        self.pool = pool
        self.owner = session_owner()
        self._lock = threading.Lock()
        self._generation = 0
        self._ticket: Ticket | None = None

    @property
    def generation(self) -> int:
        return self._generation

    @property
    def running(self) -> bool:
        """True while the current run is queued or computing."""
        t = self._ticket
        return t is not None and not t.done

    @property
    def ticket(self) -> Ticket | None:
        """The current (or last) run."""
        return self._ticket

    def ticket_done(self) -> bool:
        """True when there is no current run or it has finished."""
        t = self._ticket
        return t is None or t.done

    def _next(self) -> int:
        """Start a new generation; whatever runs or waits now is cancelled."""
        with self._lock:
            self._generation += 1
            old, self._ticket = self._ticket, None
        if old is not None:
            old.set()
        return self._generation

    def _is_stale(self, gen: int, ticket: Ticket) -> bool:
        return ticket.is_set() or gen != self._generation

    def _start(self, target: Callable[..., None], gen: int, *args: Any) -> None:
        """Queue ``target(gen, ticket, *args)`` on the pool."""

        def position(n: int | None) -> None:
            if self.on_queue is not None and gen == self._generation:
                self.on_queue(gen, n)

        pool = self.pool if self.pool is not None else get_pool()
        ticket = pool.submit(lambda t: target(gen, t, *args), owner=self.owner,
                             on_position=position,
                             on_drop=lambda: self.on_cancel(gen))  # fmt: skip
        with self._lock:
            if gen == self._generation:
                self._ticket = ticket
                return
        ticket.set()  # superseded while it was being queued

    def _submit(self, key: Hashable, *args: Any) -> int:
        """New generation; the cached result of ``key`` or ``self._work(gen, ticket, key, *args)``."""
        gen = self._next()
        hit = self.cache.get(key)
        if hit is not None:
            self.on_done(gen, hit, True)
            return gen
        self._start(self._work, gen, key, *args)  # type: ignore[attr-defined]
        return gen

    def _reporter(
        self, gen: int, ticket: Ticket, offset: float = 0.0, scale: float = 1.0
    ) -> Callable[[float], bool]:
        """``progress(fraction)`` for a solver, reporting at most every 0.1 s.

        Once the run is stale it raises :class:`~app.pool.RunCancelled`, which unwinds the
        solver at once (the runners turn it into ``on_cancel``).
        """
        last = -1.0

        def progress(frac: float) -> bool:
            nonlocal last
            if self._is_stale(gen, ticket):
                raise RunCancelled
            now = time.monotonic()
            if now - last >= PROGRESS_INTERVAL_S:
                last = now
                self.on_progress(gen, offset + scale * float(frac))
            return True

        return progress

    def cancel(self) -> None:
        """Stop the current run (its result is discarded)."""
        t = self._ticket
        if t is not None:
            t.set()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the current run; True when it has finished."""
        t = self._ticket
        return True if t is None else t.wait(timeout)
