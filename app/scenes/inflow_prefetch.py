"""Arrow-key prefetch of the two inflow scenes (Gajjar & Gray 2014, part 2 §§5–6).

After a one-slider step of φ₀ or ψ_A, S_r or γ, the exact solution and the drawn data of
the next step either way are computed into the shared caches (:mod:`.inflow_cache`), one
neighbour per event-loop turn, so that the next arrow-key step is served from them.
"""

from __future__ import annotations

import os
from functools import partial
from typing import Any, ClassVar

import panel as pn

from ..controls import profile_spec
from .cache import rounded
from .inflow_cache import XI_HEADROOM, XI_KEEP, cached_solution, cached_xi_plot, cached_xz_plot

__all__ = ["PREFETCH", "PREFETCH_DELAY_MS", "InflowPrefetch"]

#: Milliseconds after a full-resolution update at which the neighbouring slider steps are
#: precomputed into the caches (one neighbour per event-loop turn).
PREFETCH_DELAY_MS = 60
#: ``SEGCORE_EXPLORER_PREFETCH=0`` switches the prefetch off (for A/B measurements).
PREFETCH = os.environ.get("SEGCORE_EXPLORER_PREFETCH", "1") != "0"


class InflowPrefetch:
    """Prefetch of the neighbouring slider steps, mixed into :class:`~.inflow_common.InflowScene`.

    The scene provides ``controls``, ``inflow_param``, ``key()``, ``_xi_end``,
    ``n_characteristics``, ``raster_nx``/``raster_nz`` and ``active``, sets
    ``_prefetch_token = None`` and ``_prefetch_prev = {}`` when built, and calls
    :meth:`_schedule_prefetch` at the end of each update.
    """

    controls: Any
    inflow_param: ClassVar[str]
    active: bool
    _xi_end: float | None
    _prefetch_token: object
    _prefetch_prev: dict[str, float]
    fig_xi: Any
    fig_xz: Any
    shows: Any  # the scene's Scene.shows

    #: key position of each slider that the prefetch follows
    _KEY_INDEX: ClassVar[dict[str, int]] = {"Sr": 2, "gamma": 4}

    def _schedule_prefetch(self, changed: set[str], full: bool) -> None:
        """After a one-slider step, precompute the next step either way into the caches.

        A teacher stepping a slider with the arrow keys then gets each step from the
        caches (the solution, lines and rasters of both plots; ~1–2 ms instead of ~9–14 ms
        on the server).  Only the visible scene prefetches, only after a full-resolution
        update (not during a mouse drag, whose updates come faster than the delay), at most
        two neighbours, each in its own event-loop turn, and a newer update cancels it.
        """
        self._prefetch_token = token = object()
        doc = pn.state.curdoc
        if not (PREFETCH and full and doc is not None and doc.session_context is not None):
            return
        names = [n for n in (self.inflow_param, *self._KEY_INDEX) if n in changed]
        if len(names) != 1:
            return
        name = names[0]
        value = float(getattr(self.controls, name))
        step = float(self.controls.param[name].step or 0.0)
        prev = self._prefetch_prev.get(name, value)
        self._prefetch_prev = {name: value}
        if step <= 0.0:
            return
        ahead = step if value >= prev else -step
        queue = [(name, value + ahead), (name, value - ahead)]
        doc.add_timeout_callback(partial(self._prefetch, token, doc, queue), PREFETCH_DELAY_MS)

    def _prefetch(self, token: object, doc: Any, queue: list[tuple[str, float]]) -> None:
        """Timeout callback: warm the caches for one queued neighbour, then the next."""
        if token is not self._prefetch_token or not self.active or not queue:
            return
        name, value = queue.pop(0)
        lo, hi = self.controls.param[name].softbounds or (None, None)
        if (lo is None or value >= lo) and (hi is None or value <= hi):
            try:
                self._warm(name, value)
            except ValueError:
                pass  # out of the physical range: nothing to show, nothing to cache
        if queue:
            doc.add_timeout_callback(partial(self._prefetch, token, doc, queue), 1)

    def _warm(self, name: str, value: float) -> None:
        """Compute into the caches what an update to ``name = value`` would draw."""
        key = list(self.key())
        key[1 if name == self.inflow_param else self._KEY_INDEX[name]] = rounded(value)
        W = self._xi_end
        sol = cached_solution(*key, W)
        end = float(sol.default_xi_end or sol.domain[1])
        if W is None or not (XI_KEEP * W <= end <= W):
            W = rounded(end * XI_HEADROOM)
        c = self.controls
        spec = profile_spec(c.profile, rounded(c.alpha), rounded(c.beta))
        n = int(self.n_characteristics)
        # only what the next step would draw: a figure out of view is not drawn
        if self.shows(self.fig_xi):
            cached_xi_plot(*key, W, n)
        if self.shows(self.fig_xz):
            cached_xz_plot(*key, W, n, spec, int(self.raster_nx), int(self.raster_nz))
