"""Memoised solutions and plot data of the two inflow scenes (Gajjar & Gray 2014, part 2 §§5–6).

The exact solutions of homogeneous inflow (part 2 §5) and normally graded inflow (§6), the
lines, named points and rasters of their (ξ, ψ) characteristics diagram (figs 7 and 10) and
of the physical (x, z) field (fig. 13, via the inverse of the map (4.2)) are memoised in
bounded LRU caches keyed by rounded parameters, shared by every session of a process.  The
drawn lines keep exact nodes of each curve within :data:`LINE_TOLERANCE` of the axis spans.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from segcore.solution import Solution

from .. import plots
from .cache import MAXSIZE, cached_drawing_profile, cached_flux, cached_profile, shared_cache

__all__ = [
    "CHAR_POINTS",
    "FEATURE_POINTS",
    "LINE_TOLERANCE",
    "SOLVERS",
    "XI_FRAME",
    "XI_HEADROOM",
    "XI_KEEP",
    "cached_characteristics",
    "cached_solution",
    "cached_xi_plot",
    "cached_xz_plot",
]

#: Nodes kept per drawn characteristic (graded inflow gives up to 400): about one per 6 px
#: of a 600 px plot, each an exact node of the curve.
CHAR_POINTS = 96
#: Nodes kept per drawn shock, semi-shock or fan edge (graded inflow integrates up to ~650):
#: exact nodes of the curve, a few px apart on a 600 px plot.
FEATURE_POINTS = 160
#: Largest distance of a dropped node from the drawn chord, as a fraction of each axis span
#: (:func:`app.plots.simplify_lines`): a third of a pixel on a 1000 px plot.  Straight
#: (ξ, ψ) characteristics keep their two ends; a graded (ξ, ψ) diagram goes from ~5600 to
#: ~160 nodes, its (x, z) plot from ~7600 to ~800, each an exact node of its curve.
LINE_TOLERANCE = 1.0 / 3000.0

# The drawn ξ window (``xi_end`` of every cache key below):
#: the drawn ξ window is the solution's own domain end times this (room to move) …
XI_HEADROOM = 1.15
#: … and is kept while that end stays between this fraction of it and the window's end.
XI_KEEP = 0.7
#: After a preset or a change of structure the window is refitted to the domain end times
#: this: the figure is framed as in the paper (the solution fills the ξ axis).  A page load
#: frames it with :data:`XI_HEADROOM` (the first steps then leave the axis alone).
XI_FRAME = 1.04


def _solve_homogeneous(x: float, Sr: float, flux: Any, xi_end: float | None = None) -> Solution:
    from segcore.inflow.homogeneous import homogeneous

    return homogeneous(x, Sr, flux=flux, xi_end=xi_end)


def _solve_graded(x: float, Sr: float, flux: Any, xi_end: float | None = None) -> Solution:
    from segcore.inflow.graded import graded

    return graded(x, Sr, flux=flux, xi_end=xi_end)


#: problem name → solver(x, Sr, flux, xi_end) (x is φ₀ or ψ_A).
SOLVERS = {"homogeneous": _solve_homogeneous, "graded": _solve_graded}


@shared_cache(MAXSIZE)
def cached_solution(
    problem: str, x: float, Sr: float, family: str, gamma: float, xi_end: float | None = None
) -> Solution:
    """The exact solution of ``problem`` (memoised; parameters already rounded).

    ``xi_end`` extends the domain to the drawn ξ window (``None``: the solution's own).
    """
    return SOLVERS[problem](x, Sr, cached_flux(family, gamma), xi_end)


@shared_cache(MAXSIZE)
def cached_characteristics(
    problem: str, x: float, Sr: float, family: str, gamma: float, xi_end: float | None, n: int
) -> tuple[Any, ...]:
    """The solution's family of about ``n`` characteristics (Feature objects)."""
    sol = cached_solution(problem, x, Sr, family, gamma, xi_end)
    return tuple(sol.characteristics(n)) if n > 0 else ()


@shared_cache(MAXSIZE)
def cached_xi_plot(
    problem: str, x: float, Sr: float, family: str, gamma: float, xi_end: float | None, n: int
) -> dict[str, Any]:
    """Lines, points and a coarse raster of the (ξ, ψ) diagram."""
    sol = cached_solution(problem, x, Sr, family, gamma, xi_end)
    lines = plots.feature_lines(sol, max_points=FEATURE_POINTS)
    chars = cached_characteristics(problem, x, Sr, family, gamma, xi_end, n)
    lines["characteristic"] = plots.lines_of(chars, None, max_points=CHAR_POINTS)
    return {
        "lines": _simplified(lines, sol, xi_end),
        "points": plots.point_labels(sol),
        "raster": plots.field_raster(sol, None, 240, 120),
    }


@shared_cache(48)
def cached_xz_plot(
    problem: str,
    x: float,
    Sr: float,
    family: str,
    gamma: float,
    xi_end: float | None,
    n: int,
    spec: str,
    nx: int,
    nz: int,
) -> dict[str, Any]:
    """Lines, points, raster and iso-lines of the physical (x, z) plot."""
    sol = cached_solution(problem, x, Sr, family, gamma, xi_end)
    prof = cached_profile(spec)
    draw = cached_drawing_profile(spec)  # tabulated inverse of (4.2) for the curves
    lines = plots.feature_lines(sol, draw, max_points=FEATURE_POINTS)
    chars = cached_characteristics(problem, x, Sr, family, gamma, xi_end, n)
    lines["characteristic"] = plots.lines_of(chars, draw, max_points=CHAR_POINTS)
    raster = plots.field_raster(sol, prof, nx, nz)
    img = raster["image"][0]
    # iso-lines from every other raster node: smooth enough, four times cheaper; drawn by
    # the figure's merged line layer (packed with the features: no frames of their own)
    lines["iso-line"] = (
        plots.contour_lines(raster["xs"][::2], raster["zs"][::2], img[::2, ::2])
        if np.ptp(img) > 0
        else plots.empty_lines()
    )
    return {
        "lines": _simplified(lines, sol, xi_end),
        "points": plots.point_labels(sol, prof),
        "raster": raster,
    }


def _simplified(lines: dict[str, Any], sol: Solution, xi_end: float | None) -> dict[str, Any]:
    """The drawn lines within :data:`LINE_TOLERANCE` of the plot's axis spans (ψ, z ∈ [0, 1])."""
    span = float(xi_end if xi_end is not None else sol.domain[1] - sol.domain[0])
    return plots.simplify_lines(lines, LINE_TOLERANCE * span, LINE_TOLERANCE)


def _copy(d: dict[str, Any]) -> dict[str, Any]:
    """Shallow copies of the columns, so cached values are never aliased by a source."""
    return {k: (list(v) if isinstance(v, list) else v) for k, v in d.items()}
