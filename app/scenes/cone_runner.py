"""Jobs of the cone simulation for the explorer's runner (part 5, §5.4 of Gajjar's thesis).

The cone scene runs its simulations through the same :class:`~app.scenes.solver_runner.JobRunner`
as the solver scenes: one run at a time on the server-wide worker pool, a newer submission
supersedes an older one (the stale run stops at its next cancellation check, every 50
steps), finished results live in the runner's bounded LRU cache.  :class:`ConeJob` wraps a
configuration as a job ``job(progress) -> result``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from segcore.cone.simulation import ConeSimulation

from .runner import BoundedCache
from .solver_runner import Progress

__all__ = ["BoundedCache", "ConeJob", "run_job"]


def run_job(cfg: Any, progress: Callable[[float], None], cancel: Callable[[], bool]) -> Any:
    """Run one job: a :class:`ConeSimConfig`, or any job with ``run_job(progress, cancel)``.

    The bidisperse configuration and the fingering scan of :mod:`segcore.cone` offer
    ``run_job``; their results carry ``cancelled`` like :class:`ConeSimResult`.
    """
    own = getattr(cfg, "run_job", None)
    if own is not None:
        return own(progress=progress, cancel=cancel)
    return ConeSimulation(cfg).run(progress=progress, cancel=cancel)


@dataclass(frozen=True)
class ConeJob:
    """A cone configuration as a runner job: progress per output, cancel polled (§5.4)."""

    config: Any

    def __call__(self, progress: Progress) -> Any:
        return run_job(self.config, progress, progress.stale)
