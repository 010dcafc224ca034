"""Background runs of the solver scenes and the cone scene (numerics lab, part 5 §5.4).

:class:`JobRunner` runs one job at a time on the server-wide worker pool (:mod:`app.pool`).  A job is a callable
``job(progress) -> result``; ``progress(fraction)`` raises :class:`~app.pool.RunCancelled`
once the job is stale (cancelled, superseded, its session ended or past the pool's time
limit), so the segcore solvers stop at their next report (``progress=`` of
:func:`segcore.numerics.run_problem`); solvers that poll a flag instead get
``progress.stale`` (``cancel=`` of :class:`segcore.cone.simulation.ConeSimulation`).  Every
:meth:`JobRunner.submit` starts a new generation and cancels the previous one, so the newest
slider value always wins; results are kept in a small per-session LRU cache.
:meth:`JobRunner.submit_many` runs a list of jobs in one worker (a sweep).  Callbacks run in
the worker thread; the scenes hop back onto their document with ``add_next_tick_callback``.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Hashable
from typing import Any

from ..pool import RunCancelled, Ticket
from .runner import BackgroundRunner

__all__ = ["JobRunner", "Progress", "was_cancelled"]

log = logging.getLogger(__name__)


class Progress:
    """``progress(fraction)`` of a job, with :meth:`stale` for solvers that poll a flag."""

    def __init__(self, report: Callable[[float], bool], stale: Callable[[], bool]) -> None:
        self._report = report
        self.stale = stale

    def __call__(self, frac: float) -> bool:
        return self._report(frac)


def was_cancelled(res: Any) -> bool:
    """True for a result that says it stopped early (``cancelled`` key or attribute)."""
    if isinstance(res, dict):
        return bool(res.get("cancelled"))
    return bool(getattr(res, "cancelled", False))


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

    def submit(self, key: Hashable, job: Callable[[Progress], Any]) -> int:
        """Run ``job`` (or take it from the cache); returns its generation."""
        return self._submit(key, job)

    def submit_many(
        self,
        jobs: list[tuple[Hashable, Callable[[Progress], Any]]],
        on_each: Callable[[int, Any], None],
    ) -> int:
        """Run ``jobs`` one after another in one worker (a sweep); ``on_each(gen, None)`` ends it."""
        gen = self._next()
        self._start(self._work_many, gen, list(jobs), on_each)
        return gen

    def _run(
        self, gen: int, ticket: Ticket, key: Hashable, job: Any, part: tuple[float, float]
    ) -> tuple[bool, Any]:
        """``(True, result)`` of one job (cached, or run and cached), or ``(False, None)``
        after reporting its cancellation or error."""
        res = self.cache.get(key)
        if res is not None:
            return True, res
        stale = lambda: self._is_stale(gen, ticket)  # noqa: E731
        try:
            res = job(Progress(self._reporter(gen, ticket, *part), stale))
        except RunCancelled:
            self.on_cancel(gen)
            return False, None
        except ValueError as exc:
            self.on_error(gen, exc)
            return False, None
        except Exception as exc:  # keep the session alive: report, do not die silently
            log.exception("background job failed")
            self.on_error(gen, RuntimeError(f"internal error ({type(exc).__name__}): {exc}"))
            return False, None
        if stale() or was_cancelled(res):
            self.on_cancel(gen)
            return False, None
        self.cache.put(key, res)
        return True, res

    def _work(self, gen: int, ticket: Ticket, key: Hashable, job: Any) -> None:
        ok, res = self._run(gen, ticket, key, job, (0.0, 1.0))
        if ok:
            self.on_done(gen, res, False)

    def _work_many(
        self, gen: int, ticket: Ticket, jobs: list[tuple[Hashable, Any]], on_each: Any
    ) -> None:
        n = len(jobs)
        for i, (key, job) in enumerate(jobs):
            ok, res = self._run(gen, ticket, key, job, (i / n, 1.0 / n))
            if not ok:
                return
            on_each(gen, res)
        on_each(gen, None)
