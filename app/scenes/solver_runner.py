"""Background finite-volume runs for the solver scenes (numerics lab).

:class:`JobRunner` runs one job at a time on the server-wide worker pool (:mod:`app.pool`).  A job is a callable
``job(progress) -> result`` where ``progress(fraction)`` returns ``False`` once the job is
stale (cancelled, superseded, its session ended or past the pool's time limit); the
segcore solvers stop at their next check (``progress=`` of
:func:`segcore.numerics.run_problem`).  Every :meth:`JobRunner.submit` starts a new
generation and cancels the previous one, so the newest slider value always wins; results are
kept in a small per-session LRU cache.  Callbacks run in the worker thread; the scenes hop
back onto their document with ``add_next_tick_callback``.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any

from ..pool import RunCancelled, Ticket
from .runner import BackgroundRunner

__all__ = ["JobRunner"]


class JobRunner(BackgroundRunner):
    """One background worker with generations, cancellation and a result cache.

    Parameters
    ----------
    on_progress : callable(generation, fraction)
    on_done : callable(generation, result, from_cache)
    on_cancel : callable(generation)
    on_error : callable(generation, exception)
    max_items, pool :
        As for :class:`~app.scenes.runner.BackgroundRunner`.
    """

    thread_name = "solver-job"

    def __init__(
        self, on_progress, on_done, on_cancel, on_error, max_items: int = 8, pool=None
    ) -> None:
        super().__init__(on_progress, on_done, on_cancel, max_items, pool)
        self.on_error = on_error

    def submit(self, key: Hashable, job: Callable[[Callable[[float], bool]], Any]) -> int:
        """Run ``job`` (or take it from the cache); returns its generation."""
        return self._submit(key, job)

    def _work(self, gen: int, ticket: Ticket, key: Hashable, job) -> None:
        def stale() -> bool:
            return self._is_stale(gen, ticket)

        progress = self._reporter(gen, ticket)
        try:
            res = job(progress)
        except RunCancelled:
            self.on_cancel(gen)
            return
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
