"""One server-wide pool of worker threads for the explorer's background runs.

The finite-volume solves of the explorer (the numerical parts of Gajjar's thesis, part 2 §5–6
and part 4, and the cone simulation of part 5 §5.4) run here, never on the event loop.  The
pool is bounded: at most ``SEGCORE_EXPLORER_WORKERS`` threads (default: the number of CPUs)
for the whole server process, whatever the number of sessions.  Further runs wait in a FIFO
queue and are told how many runs are ahead of them.

A run is a :class:`Ticket`.  It behaves like a ``threading.Event`` for the code it runs:
``ticket.is_set()`` is True once the run is cancelled — by its owner (a newer request), by the
end of its session (:func:`session_owner` registers ``pn.state.on_session_destroyed``) or by
the time limit ``SEGCORE_EXPLORER_JOB_SECONDS`` (default 120 s) after it started.  The solvers
check it at every progress call and stop there, so the cost of any run is bounded before it
starts.

Sessions are counted here too (:class:`SessionCounter`): the entry point refuses a new
session with a short "busy" page once ``SEGCORE_EXPLORER_MAX_SESSIONS`` are open.
"""

from __future__ import annotations

import logging
import os
import threading
import time
import weakref
from collections import deque
from collections.abc import Callable, Hashable, Mapping
from typing import Any

__all__ = [
    "RunCancelled",
    "Ticket",
    "WorkerPool",
    "SessionCounter",
    "env_int",
    "get_pool",
    "session_owner",
    "SESSIONS",
]

log = logging.getLogger(__name__)

#: (default, low, high) of the explorer's serving settings (environment variables).
SETTINGS: dict[str, tuple[Callable[[], int], int, int]] = {
    "SEGCORE_EXPLORER_WORKERS": (lambda: max(1, os.cpu_count() or 1), 1, 64),
    "SEGCORE_EXPLORER_JOB_SECONDS": (lambda: 120, 1, 86_400),
    "SEGCORE_EXPLORER_MAX_SESSIONS": (lambda: 40, 1, 100_000),
}


def env_int(name: str, env: Mapping[str, str] | None = None) -> int:
    """The integer setting ``name`` from the environment (its default when unset).

    Raises
    ------
    ValueError
        When the variable is set to anything but an integer in its range.
    """
    default, lo, hi = SETTINGS[name]
    raw = (os.environ if env is None else env).get(name, "").strip()
    if not raw:
        return default()
    try:
        value = int(raw)
    except ValueError:
        value = None
    if value is None or not lo <= value <= hi:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {raw!r}")
    return value


class RunCancelled(Exception):
    """Raised by a run's progress callback once the run is cancelled.

    It unwinds the solver at once, skipping whatever the solver would still compute after a
    plain ``progress() is False`` stop (error norms, snapshots, summaries).
    """


class Ticket:
    """One run submitted to a :class:`WorkerPool` (queued → running → finished).

    ``set()`` cancels it (a queued run leaves the queue at once); ``is_set()`` is what the
    running code polls, True once cancelled or past the time limit, like an ``Event``.
    """

    def __init__(
        self,
        pool: WorkerPool,
        fn: Callable[[Ticket], Any],
        owner: Hashable | None,
        on_position: Callable[[int | None], None] | None,
        time_limit: float,
        on_drop: Callable[[], None] | None = None,
    ) -> None:
        self.pool = pool
        self.on_drop = on_drop
        self.fn = fn
        self.owner = owner
        self.on_position = on_position
        self.time_limit = float(time_limit)
        self.state = "queued"
        self.started: float | None = None
        self.expired = False
        self._cancel = threading.Event()
        self._done = threading.Event()
        self._reported: int | None = -1

    def set(self) -> None:
        """Cancel the run (it stops at its next check; a queued run never starts)."""
        self._cancel.set()
        self.pool._discard(self)

    cancel = set

    def is_set(self) -> bool:
        """True once the run is cancelled or has run longer than its time limit."""
        if self._cancel.is_set():
            return True
        if self.started is not None and time.monotonic() - self.started > self.time_limit:
            self.expired = True
            return True
        return False

    @property
    def cancelled(self) -> bool:
        return self._cancel.is_set()

    @property
    def done(self) -> bool:
        return self._done.is_set()

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the run has finished (or left the queue); True if it has."""
        return self._done.wait(timeout)

    def _dropped(self) -> None:
        self.state = "cancelled"
        self._done.set()
        if self.on_drop is not None:
            try:
                self.on_drop()
            except Exception:
                log.exception("cancel callback failed")

    def _report(self, position: int | None) -> None:
        if self.on_position is None or position == self._reported:
            return
        self._reported = position
        try:
            self.on_position(position)
        except Exception:  # a UI callback must not kill a worker
            log.exception("queue-position callback failed")


class WorkerPool:
    """A bounded set of daemon worker threads fed from one FIFO queue.

    Parameters
    ----------
    workers : int
        Maximum number of threads (and so of runs computing at once).
    time_limit : float
        Seconds a run may compute before ``Ticket.is_set()`` turns True.
    """

    def __init__(self, workers: int, time_limit: float = 120.0) -> None:
        if int(workers) < 1:
            raise ValueError(f"workers must be ≥ 1, got {workers}")
        if not time_limit > 0:
            raise ValueError(f"time_limit must be > 0 s, got {time_limit}")
        self.workers = int(workers)
        self.time_limit = float(time_limit)
        self._queue: deque[Ticket] = deque()
        self._running: set[Ticket] = set()
        self._threads: list[threading.Thread] = []
        self._idle = 0
        self._cv = threading.Condition()
        _POOLS.add(self)

    @classmethod
    def from_env(cls, env: Mapping[str, str] | None = None) -> WorkerPool:
        """The pool sized by ``SEGCORE_EXPLORER_WORKERS`` and ``SEGCORE_EXPLORER_JOB_SECONDS``."""
        return cls(
            env_int("SEGCORE_EXPLORER_WORKERS", env), env_int("SEGCORE_EXPLORER_JOB_SECONDS", env)
        )

    # -- submitting and cancelling -----------------------------------------------------
    def submit(
        self,
        fn: Callable[[Ticket], Any],
        *,
        owner: Hashable | None = None,
        on_position: Callable[[int | None], None] | None = None,
        on_drop: Callable[[], None] | None = None,
    ) -> Ticket:
        """Queue ``fn(ticket)``; ``on_position(n_ahead)`` while queued, ``None`` once it runs.

        ``on_drop()`` is called instead of ``fn`` when the run is cancelled before it starts.
        """
        ticket = Ticket(self, fn, owner, on_position, self.time_limit, on_drop)
        with self._cv:
            self._queue.append(ticket)
            if self._idle == 0 and len(self._threads) < self.workers:
                t = threading.Thread(target=self._loop, daemon=True,
                                     name=f"segcore-worker-{len(self._threads)}")  # fmt: skip
                self._threads.append(t)
                t.start()
            self._cv.notify()
            queued = list(self._queue)
        self._report(queued)
        return ticket

    def _discard(self, ticket: Ticket) -> None:
        with self._cv:
            if ticket not in self._queue:
                return
            self._queue.remove(ticket)
            queued = list(self._queue)
        ticket._dropped()
        self._report(queued)

    def cancel_owner(self, owner: Hashable) -> int:
        """Cancel every queued or running run of ``owner``; returns how many."""
        with self._cv:
            mine = [t for t in (*self._queue, *self._running) if t.owner == owner]
        for t in mine:
            t.set()
        return len(mine)

    # -- state -------------------------------------------------------------------------
    def position(self, ticket: Ticket) -> int | None:
        """Runs ahead of ``ticket`` in the queue; None once it is not queued."""
        with self._cv:
            try:
                return self._queue.index(ticket)
            except ValueError:
                return None

    def stats(self) -> dict[str, int]:
        """Threads started, runs computing, runs queued."""
        with self._cv:
            return {"threads": len(self._threads), "running": len(self._running),
                    "queued": len(self._queue)}  # fmt: skip

    # -- workers -----------------------------------------------------------------------
    @staticmethod
    def _report(queued: list[Ticket]) -> None:
        for i, t in enumerate(queued):
            t._report(i)

    def _loop(self) -> None:
        while True:
            with self._cv:
                self._idle += 1
                while not self._queue:
                    self._cv.wait()
                self._idle -= 1
                ticket = self._queue.popleft()
                ticket.state, ticket.started = "running", time.monotonic()
                self._running.add(ticket)
                queued = list(self._queue)
            self._report(queued)
            if ticket.is_set():  # cancelled while it was being taken from the queue
                with self._cv:
                    self._running.discard(ticket)
                ticket._dropped()
                continue
            ticket._report(None)
            try:
                ticket.fn(ticket)
            except RunCancelled:
                pass
            except Exception:  # the runners report their own errors; never lose a worker
                log.exception("background run failed")
            finally:
                with self._cv:
                    self._running.discard(ticket)
                    ticket.state = "finished"
                ticket._done.set()


#: Every pool of the process (a session's end cancels its runs in all of them).
_POOLS: weakref.WeakSet[WorkerPool] = weakref.WeakSet()
_POOL: WorkerPool | None = None
_POOL_LOCK = threading.Lock()


def get_pool() -> WorkerPool:
    """The server-wide pool (created from the environment on first use)."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is None:
            _POOL = WorkerPool.from_env()
        return _POOL


class SessionCounter:
    """Counts the open sessions of this process (for admission control)."""

    def __init__(self) -> None:
        self._open: set[Hashable] = set()
        self._lock = threading.Lock()

    def open(self, key: Hashable) -> int:
        with self._lock:
            self._open.add(key)
            return len(self._open)

    def close(self, key: Hashable) -> None:
        with self._lock:
            self._open.discard(key)

    def __len__(self) -> int:
        return len(self._open)


SESSIONS = SessionCounter()
_REGISTERED: set[Hashable] = set()


def session_owner() -> Hashable | None:
    """The current server session's key (None outside one); its end cancels its runs.

    The first call in a session registers ``pn.state.on_session_destroyed`` to cancel
    everything the session still has queued or running and to close it in :data:`SESSIONS`.
    """
    import panel as pn

    doc = pn.state.curdoc
    ctx = getattr(doc, "session_context", None) if doc is not None else None
    if ctx is None:
        return None
    key = ("session", id(doc))
    if key not in _REGISTERED:
        _REGISTERED.add(key)

        def destroyed(_ctx: Any, key: Hashable = key) -> None:
            _REGISTERED.discard(key)
            SESSIONS.close(key)
            n = sum(p.cancel_owner(key) for p in list(_POOLS))
            if n:
                log.info("session ended: %d background run(s) cancelled", n)

        pn.state.on_session_destroyed(destroyed)
    return key
