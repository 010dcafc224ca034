"""Arrow-key prefetch of the live scenes: the next slider step computed before it is asked.

Shared by the inflow scenes (Gajjar & Gray 2014, part 2 §§5–6; :mod:`.inflow_prefetch`)
and the breaking-wave scene (Gajjar *et al.* 2016, part 4; :mod:`.breaking`).  After a
full-resolution update that moved one slider, the neighbouring values of that slider (the
step ahead in the direction of motion first) are computed into the shared caches, one
short call per turn of the session's event loop, so that the next arrow-key step is served
from them.  A newer update cancels what is still queued; only the visible scene prefetches,
and never outside a server session.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Hashable, Iterable
from functools import partial
from typing import Any

import panel as pn

__all__ = ["PREFETCH", "PREFETCH_DELAY_MS", "NeighbourPrefetch", "Task"]

#: Milliseconds after a full-resolution update at which the neighbouring slider steps are
#: precomputed into the caches (one call per event-loop turn).
PREFETCH_DELAY_MS = 60
#: ``SEGCORE_EXPLORER_PREFETCH=0`` switches the prefetch off (for A/B measurements).
PREFETCH = os.environ.get("SEGCORE_EXPLORER_PREFETCH", "1") != "0"

#: One queued call: (the neighbour it serves, the call).  A call that raises ``ValueError``
#: (a neighbour outside the physical range) drops the other calls of its neighbour.
Task = tuple[Hashable, Callable[[], Any]]


class NeighbourPrefetch:
    """The prefetch's scheduling, mixed into a :class:`~.base.Scene`.

    The scene sets ``_prefetch_token = None`` and ``_prefetch_prev = {}`` when built, finds
    the neighbours with :meth:`_neighbours` at the end of an update and queues their calls
    with :meth:`_queue_prefetch`.
    """

    active: bool
    _prefetch_token: object
    _prefetch_prev: dict[str, float]

    def _neighbours(
        self, changed: set[str], names: Iterable[str], owner: Callable[[str], Any], full: bool
    ) -> list[tuple[str, float]]:
        """The slider values next to the current one, the step ahead first.

        Empty (and what is queued cancelled) unless this is a full-resolution update in a
        server session that moved exactly one of ``names``; ``owner(name)`` is the
        parameterized object holding ``name``.  Values outside the slider's soft bounds are
        left out.
        """
        self._prefetch_token = object()  # a newer update: what is queued is dropped
        doc = pn.state.curdoc
        if not (PREFETCH and full and doc is not None and doc.session_context is not None):
            return []
        moved = [n for n in names if n in changed]
        if len(moved) != 1:
            return []
        (name,) = moved
        obj = owner(name)
        p = obj.param[name]
        value, step = float(getattr(obj, name)), float(p.step or 0.0)
        prev = self._prefetch_prev.get(name, value)
        self._prefetch_prev = {name: value}
        if step <= 0.0:
            return []
        lo, hi = p.get_soft_bounds()
        ahead = step if value >= prev else -step
        return [
            (name, v)
            for v in (value + ahead, value - ahead)
            if (lo is None or v >= lo) and (hi is None or v <= hi)
        ]

    def _queue_prefetch(self, tasks: list[Task]) -> None:
        """Run ``tasks`` one per event-loop turn, from :data:`PREFETCH_DELAY_MS` on."""
        doc = pn.state.curdoc
        if tasks and doc is not None:
            token = self._prefetch_token
            doc.add_timeout_callback(partial(self._prefetch, token, doc, tasks), PREFETCH_DELAY_MS)

    def _prefetch(self, token: object, doc: Any, tasks: list[Task]) -> None:
        """Timeout callback: one queued call into the caches, then the next."""
        if token is not self._prefetch_token or not self.active or not tasks:
            return
        group, call = tasks.pop(0)
        try:
            call()
        except ValueError:  # out of the physical range: nothing to show, nothing to cache
            tasks = [t for t in tasks if t[0] != group]
        if tasks:
            doc.add_timeout_callback(partial(self._prefetch, token, doc, tasks), 1)
