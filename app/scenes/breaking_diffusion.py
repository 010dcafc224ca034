"""Diffusive remixing over the exact breaking wave (Gajjar et al. 2016, part 4, (1.1)).

With D_r > 0 the steady wave of part 4 §2 has no closed form; the scene relaxes (1.1) with
the remixing term, in the frame of the wave, by :func:`segcore.numerics.diffusive_wave`
(started from the exact D_r = 0 wave's cell averages, marched until steady) and draws it
over the exact (x, z) field:

- :func:`cached_relaxed`: the steady diffusive wave on the release grid (a cold start from
  the exact wave, memoised in a bounded LRU cache keyed by rounded parameters);
- :meth:`WaveDiffusionLayer.update` while a slider is dragged: the coarse grid, warm-started
  from the previous diffusive state (its difference from the previous exact wave added to
  the current exact wave) and marched for at most :data:`DRAG_CHUNKS` chunks;
- the iso-concentration lines φ = :data:`LEVELS` of that field (dashed) and the profile at
  a station x with its L1 distance ∫₀¹ |φ_{D_r} − φ_exact| dz between the diffusive and the
  exact cell averages of the column of cells that holds the station.

Every march is estimated by :func:`segcore.numerics.wave_diffusion.estimate_diffusive_wave`
(:mod:`segcore.budget`) before it starts and refused over :data:`MAX_WORK`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from segcore.numerics import kernels as K
from segcore.numerics.wave_diffusion import (
    diffusive_wave,
    estimate_diffusive_wave,
    exact_wave_cells,
    wave_time_scale,
)
from segcore.waves.breaking import breaking_wave

from .. import plots
from .cache import cached_flux, cached_profile, shared_cache
from .inflow_diffusion import FINE_POINTS, LEVELS, build_station_overlay, clear_station_overlay

__all__ = ["GRID_COMPILED", "GRID_NUMPY", "MAX_WORK", "DRAG_CHUNKS", "grid", "check_work",
           "cached_wave", "cached_relaxed", "cached_exact_cells", "cached_station_exact",
           "prefetch_relaxed", "station_exact", "station_profile",
           "WaveDiffusionLayer"]  # fmt: skip

#: (nx, nz) of the relaxation (while dragging, on release) with the compiled kernels …
GRID_COMPILED = ((32, 16), (64, 32))
#: … and with the numpy kernels (quartic and Tunuguntla fluxes, or no numba): ~30× dearer per
#: step, so nothing is relaxed while dragging (the overlay is redrawn on release).
GRID_NUMPY = (None, (16, 8))
#: Chunks (of :func:`wave_time_scale`) marched at most per drag update (warm start).
DRAG_CHUNKS = 6
#: Sub-points per cell side of the exact cell averages of a drag update's warm start.
DRAG_SUB = 2
#: Limit of one relaxation in work units (:mod:`segcore.budget`: ~1 s nominal).
MAX_WORK = 1e8
#: Sub-points per cell side of the exact reference of the station's column.
STATION_SUB = 8


def grid(family: str, gamma: float, full: bool) -> tuple[int, int] | None:
    """(nx, nz) of the relaxation: coarser while dragging, coarser on the numpy kernels
    (None: no relaxation while dragging)."""
    compiled = K.backend(cached_flux(family, gamma)) == "numba"
    drag, release = GRID_COMPILED if compiled else GRID_NUMPY
    return release if full else drag


def check_work(sol: Any, nx: int, nz: int, t_max: float) -> float:
    """The estimated work of a relaxation, or ``ValueError`` naming D_r over :data:`MAX_WORK`."""
    work = estimate_diffusive_wave(sol, nx, nz, t_max)
    if not work <= MAX_WORK:
        raise ValueError(
            f"Dr: the diffusive wave on {nx} × {nz} cells to t = {t_max:.3g} would take "
            f"{work:.3g} work units, over the explorer's limit {MAX_WORK:.3g} (set Dr = 0)"
        )
    return work


def _domain(sol: Any) -> tuple[float, float]:
    """The x extent of :func:`diffusive_wave`'s default domain: the wave's, margin 0.6."""
    return sol.x_range(margin=0.6)


def _t_max(sol: Any, chunks: int) -> float:
    return chunks * wave_time_scale(sol, *_domain(sol))


@shared_cache(64)
def cached_wave(family: str, gamma: float, spec: str, Hup: float, Hdown: float, Sr: float):
    """The exact D_r = 0 wave of part 4 §2 for the scene's rounded parameters.

    Shared by every session (a solution is immutable) and by everything the scene draws.
    """
    return breaking_wave(flux=cached_flux(family, gamma), profile=cached_profile(spec),
                         Hup=Hup, Hdown=Hdown, Sr=Sr)  # fmt: skip


@shared_cache(32)
def cached_relaxed(wkey: tuple[Any, ...], Dr: float, nx: int, nz: int):
    """The steady diffusive wave of ``wkey`` (:meth:`BreakingScene._wave_key`) from the exact one."""
    from segcore.numerics.wave_diffusion import CHUNKS

    sol = cached_wave(*wkey)
    check_work(sol, nx, nz, _t_max(sol, CHUNKS))
    return _frozen(diffusive_wave(sol, Dr, nx, nz))


@shared_cache(32)
def cached_exact_cells(wkey: tuple[Any, ...], nx: int, nz: int, sub: int = 4) -> np.ndarray:
    """The exact wave of ``wkey`` averaged over the relaxation's (nz, nx) cells (read-only).

    The same for every D_r (the domain of :func:`diffusive_wave` is the wave's extent with
    a margin of 0.6): a D_r step at a relaxed wave reuses them instead of evaluating the
    wave in every cell again (the larger part of such a step's update).
    """
    sol = cached_wave(*wkey)
    return _frozen_array(exact_wave_cells(sol, nx, nz, *_domain(sol), sub=sub))


@shared_cache(64)
def cached_station_exact(wkey: tuple[Any, ...], nx: int, nz: int, station: float) -> dict[str, Any]:
    """The exact part of :func:`station_profile` for ``wkey`` on an (nx, nz) grid (read-only)."""
    sol = cached_wave(*wkey)
    out = station_exact(sol, nx, nz, *_domain(sol), station)
    return {k: _frozen_array(v) if isinstance(v, np.ndarray) else v for k, v in out.items()}


def prefetch_relaxed(wkey: tuple[Any, ...], Dr: float, alive: Callable[[], bool]) -> Any:
    """Relax ``wkey`` at ``Dr`` on the release grid into :func:`cached_relaxed`, off the loop.

    The prefetch of a neighbouring slider step (:mod:`.prefetch`): a relaxation takes
    130–230 ms, too long for a turn of the session's event loop, so it runs on the
    server-wide worker pool (:mod:`app.pool`; the compiled kernels release the GIL), owned
    by the session, whose end cancels it.  ``alive()`` is asked as the run starts (a newer
    update has made it moot: nothing is computed).  Returns the pool's ticket, or None when
    nothing is relaxed: at D_r = 0, and on the numpy kernels (they hold the GIL, so a worker
    would slow the loop down instead).
    """
    from ..pool import get_pool, session_owner

    if Dr <= 0.0 or K.backend(cached_flux(wkey[0], wkey[1])) != "numba":
        return None
    nx, nz = GRID_COMPILED[1]  # the release grid of the compiled kernels

    def run(ticket: Any) -> None:
        if ticket.is_set() or not alive():
            return
        try:
            cached_relaxed(wkey, Dr, nx, nz)
            cached_exact_cells(wkey, nx, nz)  # the step's reference (the same for every D_r)
        except ValueError:  # an invalid neighbour, or over the budget: the step will say so
            pass

    return get_pool().submit(run, owner=session_owner())


def _frozen(w: Any) -> Any:
    w.phi.setflags(write=False)
    return w


def _frozen_array(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def warm_relaxed(wkey: tuple[Any, ...], Dr: float, nx: int, nz: int,
                 prev: dict[str, Any] | None):  # fmt: skip
    """A drag update of the wave of ``wkey``: at most :data:`DRAG_CHUNKS` chunks,
    warm-started from ``prev``."""
    sol = cached_wave(*wkey)
    t_max = _t_max(sol, DRAG_CHUNKS)
    check_work(sol, nx, nz, t_max)
    exact = cached_exact_cells(wkey, nx, nz, DRAG_SUB)
    phi0, uf = None, None
    if prev is not None:
        w = prev["wave"]
        delta = _on_grid(w.phi - prev["exact"], nz, nx)  # the release grid: block means
        if delta is not None:
            phi0 = np.clip(exact + delta, 0.0, 1.0)
            uf = sol.frame.u_wave + (w.u_frame - w.u_wave)
    return diffusive_wave(sol, Dr, nx, nz, phi0=phi0, u_frame=uf, t_max=t_max), exact


def _on_grid(a: np.ndarray, nz: int, nx: int) -> np.ndarray | None:
    """``a`` averaged in blocks onto (nz, nx) cells, or None if the grids do not nest."""
    kz, kx = a.shape[0] // nz, a.shape[1] // nx
    if kz < 1 or kx < 1 or a.shape != (nz * kz, nx * kx):
        return None
    return a.reshape(nz, kz, nx, kx).mean(axis=(1, 3))


def station_exact(sol: Any, nx: int, nz: int, x0: float, x1: float,
                  station: float) -> dict[str, Any]:  # fmt: skip
    """The exact wave in the column of (nx, nz) cells over [x0, x1] holding ``station``
    (clamped into the domain): its index ``k``, cell averages ``phi_exact``
    (:data:`STATION_SUB`² midpoints per cell) and the profile on :data:`FINE_POINTS` points."""
    dx = (x1 - x0) / nx
    k = int(np.clip(np.floor((station - x0) / dx), 0, nx - 1))
    xa = x0 + k * dx
    g = (np.arange(STATION_SUB) + 0.5) / STATION_SUB
    zs = ((np.arange(nz)[:, None] + g[None, :]) / nz).ravel()
    ref = sol.phi_xz((xa + dx * g)[None, :], zs[:, None]).reshape(nz, -1).mean(axis=1)
    x = float(np.clip(station, x0, x1))
    zf = np.linspace(0.0, 1.0, FINE_POINTS)
    return {"k": k, "x": x, "phi_exact": ref, "z_fine": zf,
            "phi_fine": sol.phi_xz(np.full_like(zf, x), zf)}  # fmt: skip


def station_profile(sol: Any, w: Any, station: float,
                    exact: dict[str, Any] | None = None) -> dict[str, Any]:  # fmt: skip
    """The column of cells holding ``station`` (clamped into the domain): φ_{D_r}, φ_exact, L1.

    ``exact``: :func:`station_exact` of ``sol`` on ``w``'s grid, if already at hand.
    """
    nz, nx = w.phi.shape
    ex = station_exact(sol, nx, nz, w.x0, w.x1, station) if exact is None else exact
    col = np.array(w.phi[:, ex["k"]])
    ref = ex["phi_exact"]
    return {
        "x": ex["x"], "clamped": ex["x"] != station, "z": np.array(w.z), "phi": col,
        "phi_exact": ref, "l1": float(np.sum(np.abs(col - ref)) / nz),
        "z_fine": ex["z_fine"], "phi_fine": ex["phi_fine"],
    }  # fmt: skip


def contours(w: Any, xlim: tuple[float, float]) -> dict[str, Any]:
    """Iso-lines φ = :data:`LEVELS` of the diffusive field over the columns inside ``xlim``."""
    keep = (w.x >= xlim[0]) & (w.x <= xlim[1])
    if keep.sum() < 2:
        return plots.empty_lines()
    # rows at the walls (z = 0, 1) continue the wall cells, so lines reach the boundaries
    z = np.concatenate([[0.0], w.z, [1.0]])
    f = w.phi[:, keep]
    field = np.concatenate([f[:1], f, f[-1:]], axis=0)
    if np.ptp(field) == 0.0:
        return plots.empty_lines()
    return plots.contour_lines(w.x[keep], z, field, LEVELS)


def l1_text(st: dict[str, Any], w: Any) -> str:
    """The text of the station's L1 distance and the relaxation (plain text, no markup; short
    lines that fit a phone's column)."""
    nz, nx = w.phi.shape
    steady = "steady" if w.converged else f"not yet steady, max|Δφ|/Δt = {w.residual:.1g}"
    where = " (clamped to the domain)" if st["clamped"] else ""
    return (f"x = {st['x']:.4g}{where}:\nL1 = ∫|φ_Dr − φ_exact| dz = {st['l1']:.4f}\n"
            f"({nx} × {nz} cells, t = {w.t:.3g},\n{steady})")  # fmt: skip


_LATER = "\nredrawn when the slider is released"


class WaveDiffusionLayer:
    """The D_r > 0 overlay of the breaking-wave scene: contours over (x, z), a station's profile.

    Parameters
    ----------
    fxz : bokeh figure
        The scene's φ(x, z) plot: the dashed iso-lines and the station's line go on it.
    """

    def __init__(self, fxz: Any) -> None:
        from ..figures import live

        # live like the field under them: a D_r step repaints only the overlays
        lines, r1, r2 = build_station_overlay(self, fxz, "φ(x, z) plot")
        live(lines, self.span, r1, r2, self.label)
        self._prev: dict[str, Any] | None = None
        self._rkey: Any = None
        self._last: Any = None
        self.result: dict[str, Any] | None = None

    def clear(self) -> None:
        """D_r = 0: nothing drawn, nothing computed."""
        if self._last is None:
            return
        clear_station_overlay(self)
        self._last = self._prev = self._rkey = self.result = None

    def update(self, wkey: tuple[Any, ...], Dr: float, station: float, full: bool,
               xlim: tuple[float, float]) -> dict[str, Any]:  # fmt: skip
        """Relax and draw the diffusive wave of ``wkey`` (coarse and warm while dragging).

        The exact wave's cell averages and the station's exact column come from shared
        caches (the same for every D_r), so a step to a relaxed D_r only redraws.
        """
        family, gamma = wkey[0], wkey[1]
        cells = grid(family, gamma, full)
        if cells is None:  # numpy kernels, dragging: the last overlay stays until the release
            if self.result is not None and not self.label.text.endswith(_LATER):
                self.label.text += _LATER
            return self.result  # type: ignore[return-value]
        nx, nz = cells
        rkey = (wkey, Dr, nx, nz)
        if self._rkey != rkey:  # a new relaxation (the station alone only redraws)
            if full:
                w = cached_relaxed(wkey, Dr, nx, nz)
                exact = cached_exact_cells(wkey, nx, nz)
            else:
                w, exact = warm_relaxed(wkey, Dr, nx, nz, self._prev)
            # the next drag's warm start
            self._prev = {"wave": w, "exact": exact, "wkey": wkey}
            self._rkey = rkey
        if self._last != (rkey, station, xlim) or self.result is None:
            self._draw(self._prev["wkey"], self._prev["wave"], station, xlim)
            self._last = (rkey, station, xlim)
        return self.result  # type: ignore[return-value]

    def _draw(self, wkey: tuple[Any, ...], w: Any, station: float,
              xlim: tuple[float, float]) -> None:  # fmt: skip
        from ..figures import set_data

        joined = plots.join_lines(contours(w, xlim))
        set_data(self.src_lines, {"xs": joined["xs"], "ys": joined["ys"]})
        nz, nx = w.phi.shape
        ex = cached_station_exact(wkey, nx, nz, station)
        st = station_profile(cached_wave(*wkey), w, station, exact=ex)
        set_data(self.src_exact, {"phi": st["phi_fine"], "z": st["z_fine"]})
        # the cell averages as a step profile over each cell's height
        edges = np.arange(nz + 1) / nz
        set_data(self.src_dr, {"phi": np.repeat(st["phi"], 2),
                               "z": np.column_stack([edges[:-1], edges[1:]]).ravel()})  # fmt: skip
        self.label.text = l1_text(st, w)
        self.span.location = st["x"]
        self.span.visible = True
        self.result = {**st, "wave": w, "n": w.phi.shape}
