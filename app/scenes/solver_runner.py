"""Background finite-volume runs for the solver scenes (numerics lab).

:class:`JobRunner` runs one job at a time in a daemon thread.  A job is a callable
``job(progress) -> result`` where ``progress(fraction)`` returns ``False`` once the job is
stale; the segcore solvers stop at their next check (``progress=`` of
:func:`segcore.numerics.run_problem`).  Every :meth:`JobRunner.submit` starts a new
generation and cancels the previous one, so the newest slider value always wins; results are
kept in a small per-session LRU cache.  Callbacks run in the worker thread; the scenes hop
back onto their document with ``add_next_tick_callback``.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Hashable
from typing import Any

from .cone_runner import BoundedCache

__all__ = ["JobRunner"]


class JobRunner:
    """One background worker with generations, cancellation and a result cache.

    Parameters
    ----------
    on_progress : callable(generation, fraction)
    on_done : callable(generation, result, from_cache)
    on_cancel : callable(generation)
    on_error : callable(generation, exception)
    """

    def __init__(self, on_progress, on_done, on_cancel, on_error, max_items: int = 8) -> None:
        self.on_progress = on_progress
        self.on_done = on_done
        self.on_cancel = on_cancel
        self.on_error = on_error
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

    def submit(self, key: Hashable, job: Callable[[Callable[[float], bool]], Any]) -> int:
        """Run ``job`` (or take it from the cache); returns its generation."""
        with self._lock:
            self._generation += 1
            self._event.set()  # the previous run is stale now
            self._event = threading.Event()
            gen, ev = self._generation, self._event
        hit = self.cache.get(key)
        if hit is not None:
            self.on_done(gen, hit, True)
            return gen
        t = threading.Thread(target=self._work, args=(gen, ev, key, job), daemon=True,
                             name=f"solver-job-{gen}")  # fmt: skip
        self._thread = t
        t.start()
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

    def _work(self, gen: int, ev: threading.Event, key: Hashable, job) -> None:
        def stale() -> bool:
            return ev.is_set() or gen != self._generation

        def progress(frac: float) -> bool:
            if stale():
                return False
            self.on_progress(gen, float(frac))
            return True

        try:
            res = job(progress)
        except ValueError as exc:
            self.on_error(gen, exc)
            return
        except Exception as exc:  # keep the session alive: report, do not die silently
            self.on_error(gen, RuntimeError(f"internal error ({type(exc).__name__}): {exc}"))
            return
        if stale() or (isinstance(res, dict) and res.get("cancelled")):
            self.on_cancel(gen)
            return
        self.cache.put(key, res)
        self.on_done(gen, res, False)
