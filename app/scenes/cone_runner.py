"""Background runs of the cone simulation for the explorer (part 5, §5.4 of Gajjar's thesis).

:class:`SimRunner` runs one simulation at a time on the server-wide worker pool.  Each
:meth:`SimRunner.submit` starts a new *generation*; an older run sees that it is stale at its next cancellation check (every 50
steps) and stops, so the newest slider values always win.  Finished results live in a bounded
LRU cache (``max_items``) owned by the runner, i.e. by one session.  The callbacks are called
from the worker thread; the scene schedules the UI work on its document.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any

from segcore.cone.simulation import ConeSimConfig, ConeSimResult, ConeSimulation

from ..pool import RunCancelled, Ticket
from .runner import BackgroundRunner, BoundedCache

__all__ = ["BoundedCache", "SimRunner", "run_job"]


def run_job(cfg: Any, progress: Callable[[float], None], cancel: Callable[[], bool]) -> Any:
    """Run one job: a :class:`ConeSimConfig`, or any job with ``run_job(progress, cancel)``.

    The bidisperse configuration and the fingering scan of :mod:`segcore.cone` offer
    ``run_job``; their results carry ``cancelled`` like :class:`ConeSimResult`.
    """
    own = getattr(cfg, "run_job", None)
    if own is not None:
        return own(progress=progress, cancel=cancel)
    return ConeSimulation(cfg).run(progress=progress, cancel=cancel)


class SimRunner(BackgroundRunner):
    """Runs :class:`ConeSimulation` on the worker pool; newer submissions supersede older.

    The callbacks and the cache size are those of :class:`BackgroundRunner`.
    """

    thread_name = "cone-sim"

    def submit(self, key: Hashable, config: ConeSimConfig) -> int:
        """Start (or fetch from the cache) the run of ``config``; returns its generation."""
        return self._submit(key, config)

    def submit_many(
        self,
        jobs: list[tuple[Hashable, ConeSimConfig]],
        on_each: Callable[[int, ConeSimResult | None], None],
    ) -> int:
        """Run ``jobs`` one after another in one worker (a sweep); ``on_each(gen, None)`` ends it."""
        gen = self._next()
        self._start(self._work_many, gen, list(jobs), on_each)
        return gen

    def _work_many(
        self,
        gen: int,
        ticket: Ticket,
        jobs: list[tuple[Hashable, ConeSimConfig]],
        on_each: Callable[[int, ConeSimResult | None], None],
    ) -> None:
        def stale() -> bool:
            return self._is_stale(gen, ticket)

        n = len(jobs)
        for i, (key, cfg) in enumerate(jobs):
            res = self.cache.get(key)
            if res is None:
                progress = self._reporter(gen, ticket, i / n, 1.0 / n)
                try:
                    res = run_job(cfg, progress, stale)
                except RunCancelled:
                    self.on_cancel(gen)
                    return
                if res.cancelled or stale():
                    self.on_cancel(gen)
                    return
                self.cache.put(key, res)
            on_each(gen, res)
        on_each(gen, None)

    def _work(self, gen: int, ticket: Ticket, key: Hashable, cfg: ConeSimConfig) -> None:
        def stale() -> bool:
            return self._is_stale(gen, ticket)

        progress = self._reporter(gen, ticket)
        try:
            res = run_job(cfg, progress, stale)
        except RunCancelled:
            self.on_cancel(gen)
            return
        except Exception:  # pragma: no cover - reported as a cancellation
            self.on_cancel(gen)
            raise
        if res.cancelled or stale():
            self.on_cancel(gen)
            return
        self.cache.put(key, res)
        self.on_done(gen, res, False)
