"""Diffusive remixing over the exact inflow solutions (Gajjar & Gray 2014, part 2 §§5–6).

With a remixing coefficient D_r > 0 the inflow problems of part 2 become

    φ_ξ + (−S_r F(φ))_ψ = (D_r φ_ψ)_ψ,   zero total flux through ψ = 0 and 1,

((4.3) and (2.21) of part 2 with the remixing term of part 3, (3.2)); they have no closed
form, so the scene marches them by finite volumes (:func:`segcore.numerics.march_xi`) and
draws them over the exact D_r = 0 solution:

- :func:`cached_march`: the march on ``n`` cells of ψ ∈ [0, 1] to the drawn ξ window, with
  :data:`FIELD_COLUMNS` evenly spaced profiles kept for the contour lines;
- :func:`cached_contours`: iso-concentration lines of that field in physical (x, z)
  (x = ξ, z = z(ψ) by the inverse of the map (4.2));
- :func:`cached_station`: the profile at a station x, marched on from the last kept profile
  upstream of it, with its L1 distance ∫₀¹ |φ_{D_r} − φ_exact| dψ from the exact D_r = 0
  solution's cell averages.

Every march is estimated by :func:`segcore.budget.estimate_march` before it starts and
refused over :data:`MAX_WORK`.  All results are memoised in bounded LRU caches keyed by
rounded parameters; the arrays are read-only.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from segcore.budget import estimate_march
from segcore.numerics import inflow_cells, march_xi
from segcore.numerics import kernels as K
from segcore.numerics.reference import cell_mean, l1_error

from .. import plots
from ..theme import CURRENT
from .cache import cached_drawing_profile, cached_flux, shared_cache
from .inflow_cache import cached_solution

__all__ = [
    "SCHEME",
    "FIELD_COLUMNS",
    "MAX_WORK",
    "overlay_cells",
    "check_overlay_work",
    "cached_march",
    "cached_contours",
    "cached_station",
    "build_station_overlay",
    "clear_station_overlay",
    "NO_OVERLAY",
]

#: The scheme of the overlay: second order, one step per CFL step (cheapest per ξ).
SCHEME = "hancock-minmod"
#: Kept profiles over the drawn window (the contour field's columns, plus ξ = 0).
FIELD_COLUMNS = 60
#: Cells across the depth: (while dragging, on release) with the compiled kernels …
CELLS_COMPILED = (64, 160)
#: … and with the numpy kernels (non-cubic fluxes, or no numba): ~30× dearer per step.
CELLS_NUMPY = (24, 48)
#: Limit of one overlay march in work units (:mod:`segcore.budget`: ~0.2 s nominal).
MAX_WORK = 2e7
#: Sub-cells of the exact cell averages of the L1 reference (4 Gauss points each): a jump
#: inside a cell costs at most ~0.35/(16 N) of L1 (2e-4 at N = 160).
REFERENCE_SUB = 16
#: Levels of the diffusive contour lines (those of the exact iso-lines).
LEVELS = (0.1, 0.3, 0.5, 0.7, 0.9)
#: Points of the exact profile drawn at the station.
FINE_POINTS = 401
#: The station figure's text while no diffusive solution is drawn (D_r = 0, the default).
NO_OVERLAY = "No remixing drawn:\nD_r > 0 marches the diffusive\nsolution and draws it here"
#: Line style of the diffusive solution (its contours and its profile).
DIFFUSIVE_STYLE: dict[str, Any] = {"line_color": CURRENT, "line_width": 2.2, "line_dash": "dashed"}


def overlay_cells(family: str, gamma: float, full: bool) -> int:
    """Cells of the overlay: fewer while a slider is dragged, fewer on the numpy kernels."""
    compiled = K.backend(cached_flux(family, gamma)) == "numba"
    drag, release = CELLS_COMPILED if compiled else CELLS_NUMPY
    return release if full else drag


def check_overlay_work(
    n: int, xi: float, Sr: float, flux: Any, snapshots: int = 0, name: str = "Dr"
) -> float:
    """The estimated work of an overlay march, or ``ValueError`` (naming ``name``) over
    :data:`MAX_WORK` (:func:`segcore.budget.estimate_march` and the kept profiles)."""
    work = estimate_march(n, xi, Sr, flux, SCHEME) + float(n) * snapshots
    if not work <= MAX_WORK:
        raise ValueError(
            f"{name}: the diffusive overlay to x = {xi:.4g} on {n} cells would take {work:.3g} "
            f"work units, over the explorer's limit {MAX_WORK:.3g} (set Dr = 0, or raise S_r "
            f"to shorten the domain)"
        )
    return work


def _frozen(a: Any) -> np.ndarray:
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


@shared_cache(32)
def cached_march(
    problem: str, x: float, Sr: float, family: str, gamma: float, Dr: float, xi_end: float, n: int
) -> dict[str, Any]:
    """The diffusive march to ``xi_end`` on ``n`` cells: ``xi`` (M+1), ``psi`` (n), ``phi``.

    ``phi[k]`` holds the cell averages at ``xi[k]`` (``xi[0] = 0``, the inflow (5.1) or
    (6.1) of part 2; M = :data:`FIELD_COLUMNS`).
    """
    flux = cached_flux(family, gamma)
    check_overlay_work(n, xi_end, Sr, flux, FIELD_COLUMNS)
    res = march_xi(flux, Sr, inflow_cells(problem, x, n), xi_end, SCHEME, Dr=Dr,
                   snapshots=FIELD_COLUMNS)  # fmt: skip
    return {
        "xi": _frozen(res.history["t"]),
        "psi": _frozen((np.arange(n) + 0.5) / n),
        "phi": _frozen(res.history["phi"]),
        "backend": res.backend,
    }


@shared_cache(32)
def cached_contours(
    problem: str,
    x: float,
    Sr: float,
    family: str,
    gamma: float,
    Dr: float,
    xi_end: float,
    n: int,
    spec: str,
) -> dict[str, Any]:
    """Iso-concentration lines φ = :data:`LEVELS` of the diffusive field in (x, z)."""
    d = cached_march(problem, x, Sr, family, gamma, Dr, xi_end, n)
    # rows at the walls (ψ = 0, 1) continue the wall cells, so lines reach the boundaries
    psi = np.concatenate([[0.0], d["psi"], [1.0]])
    field = np.concatenate([d["phi"][:, :1], d["phi"], d["phi"][:, -1:]], axis=1)
    if np.ptp(field) == 0.0:
        return plots.empty_lines()
    z = cached_drawing_profile(spec).z_of_psi(psi)  # x = ξ, z = z(ψ): the map (4.2)
    return plots.contour_lines(d["xi"], z, field.T, LEVELS)


@shared_cache(64)
def cached_station(
    problem: str,
    x: float,
    Sr: float,
    family: str,
    gamma: float,
    Dr: float,
    xi_end: float,
    n: int,
    station: float,
) -> dict[str, Any]:
    """The diffusive profile at ξ = ``station`` and its L1 distance from the exact one.

    Marched on from the last kept profile at ξ ≤ ``station`` (the march does not depend on
    ξ explicitly, so this is the march from the inflow).  Returns ``psi`` (cell centres),
    ``phi`` (D_r cell averages), ``phi_exact`` (exact D_r = 0 cell averages) and ``l1``.
    """
    d = cached_march(problem, x, Sr, family, gamma, Dr, xi_end, n)
    flux = cached_flux(family, gamma)
    k = int(np.searchsorted(d["xi"], station, side="right")) - 1
    rest = station - float(d["xi"][k])
    phi = np.array(d["phi"][k])
    if rest > 0.0:
        check_overlay_work(n, rest, Sr, flux, name="station")
        phi = march_xi(flux, Sr, phi, rest, SCHEME, Dr=Dr).phi
    sol = cached_solution(problem, x, Sr, family, gamma, xi_end)
    ref = cell_mean(lambda p: sol.phi(np.full_like(p, station), p), n, 0.0, 1.0, REFERENCE_SUB)
    return {
        "psi": d["psi"],
        "phi": _frozen(phi),
        "phi_exact": _frozen(ref),
        "l1": l1_error(phi, ref),
        "xi": float(station),
    }


def _station_profile(problem: str, key: tuple[Any, ...], station: float) -> dict[str, Any]:
    """The exact D_r = 0 profile at ``station`` on :data:`FINE_POINTS` points of ψ."""
    sol = cached_solution(*key)
    psi = np.linspace(0.0, 1.0, FINE_POINTS)
    return {"psi": psi, "phi": sol.phi(np.full_like(psi, station), psi)}


def build_station_overlay(layer: Any, fxz: Any, plot: str) -> tuple[Any, Any, Any]:
    """The parts of a D_r > 0 overlay that every scene shares, set as attributes of ``layer``.

    On ``fxz`` (the scene's φ(x, z) plot): the dashed iso-lines of the diffusive field
    (``src_lines``) and the station's vertical line (``span``, hidden).  The station's profile
    figure (``figure``, in ``pane``, always laid out): the exact D_r = 0 profile
    (``src_exact``), the diffusive cell averages (``src_dr``), a text label (``label``, the
    note :data:`NO_OVERLAY` while nothing is drawn), and a legend of static
    twins above the frame (live lines never repaint a legend), ``plot`` naming ``fxz`` in it.
    Returns the renderers of the iso-lines, the exact and the diffusive profile.
    """
    import panel as pn
    from bokeh.models import ColumnDataSource, Label, Span

    from ..figures import legend_above, make_figure
    from ..theme import INK

    layer.src_lines = ColumnDataSource({"xs": [], "ys": []})
    lines = fxz.multi_line("xs", "ys", source=layer.src_lines, **DIFFUSIVE_STYLE)
    layer.span = Span(location=0.0, dimension="height", line_color=CURRENT, line_width=1.5,
                      line_dash="dotted", visible=False)  # fmt: skip
    fxz.add_layout(layer.span)
    f = make_figure(
        r"Profile at the station: exact $$D_r = 0$$ and diffusive $$D_r \gt 0$$",
        r"$$\phi$$ (small-particle concentration)",
        r"$$z$$ (height, dimensionless)",
        x_range=(-0.02, 1.02),
        y_range=(-0.03, 1.03),
    )
    layer.src_exact = ColumnDataSource({"phi": [], "z": []})
    layer.src_dr = ColumnDataSource({"phi": [], "z": []})
    r1 = f.line("phi", "z", source=layer.src_exact, line_color=INK, line_width=2.5)
    r2 = f.line("phi", "z", source=layer.src_dr, **DIFFUSIVE_STYLE)
    f.line([np.nan], [np.nan], line_color=INK, line_width=2.5, legend_label="exact, D_r = 0")
    f.line([np.nan], [np.nan], legend_label="finite volumes, D_r > 0 (also the dashed "
           f"contours of the {plot})", **DIFFUSIVE_STYLE)  # fmt: skip
    legend_above(f, ncols=1)
    layer.label = Label(x=0.03, y=0.97, text=NO_OVERLAY, text_baseline="top",
                        text_font_size="11pt", background_fill_color="white",
                        background_fill_alpha=0.8)  # fmt: skip
    f.add_layout(layer.label)
    layer.figure = f
    # always shown, empty but for :data:`NO_OVERLAY` at D_r = 0: showing or hiding a figure
    # lays the whole page out anew, which would make every step of D_r from 0 a page's
    # layout (and leave the figures in view unknown until the page's next report)
    layer.pane = pn.pane.Bokeh(f, sizing_mode="stretch_width")
    return lines, r1, r2


def clear_station_overlay(layer: Any) -> None:
    """Empty what :func:`build_station_overlay` drew for ``layer`` (its figure stays)."""
    from ..figures import set_data

    set_data(layer.src_lines, {"xs": [], "ys": []})
    for src in (layer.src_exact, layer.src_dr):
        set_data(src, {"phi": [], "z": []})
    layer.label.text = NO_OVERLAY
    layer.span.visible = False


class DiffusionLayer:
    """The D_r > 0 overlay of an inflow scene: contours over (x, z), a station's profile.

    Parameters
    ----------
    fxz : bokeh figure
        The scene's physical (x, z) plot: the diffusive contour lines and the station's
        vertical line are drawn on it (overlay level, hidden while D_r = 0).
    """

    def __init__(self, fxz: Any) -> None:
        from ..figures import live

        self.lines, r1, r2 = build_station_overlay(self, fxz, "(x, z) plot")
        live(self.lines, self.span, r1, r2, self.label)
        self._last: Any = None

    def clear(self) -> None:
        """D_r = 0: nothing drawn, nothing computed (the scene as without the overlay)."""
        if self._last is None:
            return
        clear_station_overlay(self)
        self._last = None

    def update(self, key: tuple[Any, ...], Dr: float, spec: str, station: float,
               full: bool) -> dict[str, Any]:  # fmt: skip
        """Draw the overlay of the exact solution ``key`` (its cache key with the window).

        Returns the station's result (:func:`cached_station`) and the cell count ``n``.
        """
        from ..figures import set_data

        problem, x, Sr, family, gamma, W = key
        n = overlay_cells(family, gamma, full)
        dkey = (problem, x, Sr, family, gamma, Dr, W, n)
        st = cached_station(*dkey, station)
        if self._last == (dkey, spec, station):
            return {**st, "n": n}
        draw = cached_drawing_profile(spec)
        joined = plots.join_lines(cached_contours(*dkey, spec))
        set_data(self.src_lines, {"xs": joined["xs"], "ys": joined["ys"]})
        ex = _station_profile(problem, key, station)
        set_data(self.src_exact, {"phi": ex["phi"], "z": draw.z_of_psi(ex["psi"])})
        set_data(self.src_dr, {"phi": np.array(st["phi"]), "z": draw.z_of_psi(st["psi"])})
        self.label.text = l1_text(st["l1"], station, n)
        self.span.location = float(station)
        self.span.visible = True
        self._last = (dkey, spec, station)
        return {**st, "n": n}


def l1_text(l1: float, station: float, n: int) -> str:
    """The text of the L1 distance at the station (plain text, no markup; short lines that
    fit a phone's column)."""
    return f"x = {station:.4g}:\nL1 = ∫|φ_Dr − φ_exact| dψ = {l1:.4f}\n(N = {n} cells)"
