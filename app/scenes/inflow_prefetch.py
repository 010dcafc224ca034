"""Arrow-key prefetch of the two inflow scenes (Gajjar & Gray 2014, part 2 §§5–6).

After a one-slider step of φ₀ or ψ_A, S_r, γ or the number of characteristics drawn, the
exact solution and the drawn data of the next step either way are computed into the shared
caches (:mod:`.inflow_cache`), one neighbour per event-loop turn, so that the next arrow-key
step is served from them.
"""

from __future__ import annotations

from functools import partial
from typing import Any, ClassVar

from ..controls import profile_spec
from .cache import rounded
from .inflow_cache import XI_HEADROOM, XI_KEEP, cached_solution, cached_xi_plot, cached_xz_plot
from .prefetch import PREFETCH, PREFETCH_DELAY_MS, NeighbourPrefetch

__all__ = ["PREFETCH", "PREFETCH_DELAY_MS", "InflowPrefetch"]

#: The scene's own slider whose steps are prefetched too: the same solution, its
#: characteristics recomputed and both plots' lines redrawn (the costliest part of a step).
_COUNT = "n_characteristics"


class InflowPrefetch(NeighbourPrefetch):
    """Prefetch of the neighbouring slider steps, mixed into :class:`~.inflow_common.InflowScene`.

    The scene provides ``controls``, ``inflow_param``, ``key()``, ``_xi_end``,
    ``n_characteristics``, ``raster_nx``/``raster_nz`` and ``active``, sets
    ``_prefetch_token = None`` and ``_prefetch_prev = {}`` when built, and calls
    :meth:`_schedule_prefetch` at the end of each update.
    """

    controls: Any
    inflow_param: ClassVar[str]
    _xi_end: float | None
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
        two neighbours, each in its own event-loop turn, and a newer update cancels it
        (:class:`~.prefetch.NeighbourPrefetch`).
        """
        names = (self.inflow_param, *self._KEY_INDEX, _COUNT)
        near = self._neighbours(changed, names, self._owner, full)
        self._queue_prefetch([((n, v), partial(self._warm, n, v)) for n, v in near])

    def _owner(self, name: str) -> Any:
        """The parameterized object holding slider ``name``: the scene for its own count."""
        return self if name == _COUNT else self.controls

    def _warm(self, name: str, value: float) -> None:
        """Compute into the caches what an update to ``name = value`` would draw."""
        key = list(self.key())
        if name != _COUNT:
            key[1 if name == self.inflow_param else self._KEY_INDEX[name]] = rounded(value)
        W = self._xi_end
        sol = cached_solution(*key, W)
        end = float(sol.default_xi_end or sol.domain[1])
        if W is None or not (XI_KEEP * W <= end <= W):
            W = rounded(end * XI_HEADROOM)
        c = self.controls
        spec = profile_spec(c.profile, rounded(c.alpha), rounded(c.beta))
        n = int(value) if name == _COUNT else int(self.n_characteristics)
        # only what the next step would draw: a figure out of view is not drawn
        if self.shows(self.fig_xi):
            cached_xi_plot(*key, W, n)
        if self.shows(self.fig_xz):
            cached_xz_plot(*key, W, n, spec, int(self.raster_nx), int(self.raster_nz))
