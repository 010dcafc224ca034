"""Shared machinery of the two inflow scenes (Gajjar & Gray 2014, part 2 §§5–6).

Both scenes show the same pair of solution plots — the (ξ, ψ) characteristics diagram
(figs 7 and 10 of part 2) and the physical (x, z) concentration field for the chosen velocity
profile (fig. 13, via the inverse of the map (4.2)) — next to a problem-specific parameter
diagram and a problem-specific curve.  The solutions, their plotted lines and their rasters
are memoised in bounded LRU caches keyed by rounded parameters.
"""

from __future__ import annotations

import os
from functools import lru_cache, partial
from typing import Any, ClassVar

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource

from segcore.params import PARAMETERS
from segcore.solution import Solution

from .. import plots
from ..controls import profile_spec
from ..debounce import in_session
from ..figures import (
    FieldLayer,
    FittedRange,
    MergedFeatureLayer,
    PinLayer,
    PointLayer,
    csv_download,
    figure_grid,
    legend_above,
    live,
    make_figure,
    set_data,
)
from ..theme import fmt
from .base import Scene, pin_buttons, profile_sliders, selector, slider
from .cache import MAXSIZE, cached_drawing_profile, cached_flux, cached_profile, rounded
from .drag import DragRefine
from .inflow_diffusion import DiffusionLayer

__all__ = ["InflowScene", "cached_solution", "cached_xi_plot", "cached_xz_plot", "SOLVERS"]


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


#: Milliseconds after a full-resolution update at which the neighbouring slider steps are
#: precomputed into the caches (one neighbour per event-loop turn).
PREFETCH_DELAY_MS = 60
#: ``SEGCORE_EXPLORER_PREFETCH=0`` switches the prefetch off (for A/B measurements).
PREFETCH = os.environ.get("SEGCORE_EXPLORER_PREFETCH", "1") != "0"

#: The drawn ξ window is the solution's own domain end times this (room to move) …
XI_HEADROOM = 1.15
#: … and is kept while that end stays between this fraction of it and the window's end.
XI_KEEP = 0.7
#: After a preset or a change of structure the window is refitted to the domain end times
#: this: the figure is framed as in the paper (the solution fills the ξ axis).
XI_FRAME = 1.04


def _solve_homogeneous(x: float, Sr: float, flux: Any, xi_end: float | None = None) -> Solution:
    from segcore.inflow.homogeneous import homogeneous

    return homogeneous(x, Sr, flux=flux, xi_end=xi_end)


def _solve_graded(x: float, Sr: float, flux: Any, xi_end: float | None = None) -> Solution:
    from segcore.inflow.graded import graded

    return graded(x, Sr, flux=flux, xi_end=xi_end)


#: problem name → solver(x, Sr, flux, xi_end) (x is φ₀ or ψ_A).
SOLVERS = {"homogeneous": _solve_homogeneous, "graded": _solve_graded}


@lru_cache(maxsize=MAXSIZE)
def cached_solution(
    problem: str, x: float, Sr: float, family: str, gamma: float, xi_end: float | None = None
) -> Solution:
    """The exact solution of ``problem`` (memoised; parameters already rounded).

    ``xi_end`` extends the domain to the drawn ξ window (``None``: the solution's own).
    """
    return SOLVERS[problem](x, Sr, cached_flux(family, gamma), xi_end)


@lru_cache(maxsize=MAXSIZE)
def cached_characteristics(
    problem: str, x: float, Sr: float, family: str, gamma: float, xi_end: float | None, n: int
) -> tuple[Any, ...]:
    """The solution's family of about ``n`` characteristics (Feature objects)."""
    sol = cached_solution(problem, x, Sr, family, gamma, xi_end)
    return tuple(sol.characteristics(n)) if n > 0 else ()


@lru_cache(maxsize=MAXSIZE)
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


@lru_cache(maxsize=48)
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


#: ψ and z axes: the unit interval and a margin for the points on the walls.
_UNIT_RANGE = (-0.03, 1.03)


def _solution_figure(title: str, xlabel: str, ylabel: str) -> Any:
    """A solution plot: ψ or z over the unit interval, ξ or x over the window (set later)."""
    return make_figure(title, xlabel, ylabel, x_range=(0.0, 1.0), y_range=_UNIT_RANGE)


#: Fill colours of the three regions of a parameter diagram (figs 8 and 11 of part 2).
REGION_COLOURS = ("#fde9d2", "#f6c08a", "#e38b4a")


def diagram_figure(title: str, ylabel: str) -> Any:
    """A parameter diagram over γ ∈ [0, 1] and an inflow parameter ∈ [0, 1]; a tap picks."""
    return make_figure(
        title,
        r"$$\gamma$$ (flux asymmetry, dimensionless)",
        ylabel,
        tools="tap,pan,wheel_zoom,reset,save",
        x_range=(-0.01, 1.01),
        y_range=(-0.01, 1.01),
    )


def shade_regions(fig: Any, source: ColumnDataSource, bands: Any) -> None:
    """Fill the regions of a parameter diagram: ``bands`` holds (bottom, top, label) columns."""
    for (bottom, top, label), colour in zip(bands, REGION_COLOURS, strict=True):
        fig.varea("gamma", bottom, top, source=source, fill_color=colour, legend_label=label)


def mark_paper_cases(fig: Any, x: list[float], y: list[float], label: str) -> None:
    """Black crosses at the parameters of the paper's figures of the solutions."""
    fig.scatter(x, y, marker="x", size=12, line_width=2.5, color="#111111", legend_label=label)


def curve_figure(title: str, xlabel: str, ylabel: str, **kwargs: Any) -> Any:
    """A curve against γ or the inflow parameter ∈ [0, 1]; its y axis is fitted later."""
    return make_figure(title, xlabel, ylabel, x_range=(-0.02, 1.02), y_range=(0.0, 1.0), **kwargs)


def _copy(d: dict[str, Any]) -> dict[str, Any]:
    """Shallow copies of the columns, so cached values are never aliased by a source."""
    return {k: (list(v) if isinstance(v, list) else v) for k, v in d.items()}


class InflowScene(DragRefine, Scene):
    """Common base of the homogeneous and normally graded scenes."""

    problem: ClassVar[str] = ""
    #: The control holding the inflow parameter (``phi0`` or ``psiA``).
    inflow_param: ClassVar[str] = ""
    structure_names: ClassVar[dict[str, str]] = {}

    n_characteristics = param.Integer(24, bounds=(0, 80), label="characteristics drawn")
    raster_nx = param.Integer(400, bounds=(20, 2000), precedence=-1)
    raster_nz = param.Integer(200, bounds=(10, 1000), precedence=-1)

    local_watch = ("n_characteristics", "station")
    url_parameters = ("station",)

    # -- problem hooks -------------------------------------------------------------------
    def _build_extra(self) -> None:
        """Create the parameter diagram and the problem's curve (append to self.figures)."""

    def _update_extra(self, sol: Solution, changed: set[str]) -> None:
        """Update the parameter diagram and the problem's curve."""

    def values_rows(self, sol: Solution) -> list[tuple[str, str]]:
        """(quantity, value) rows for the summary table."""
        return []

    # -- the parameter diagram's current point --------------------------------------------
    def add_current_point(self, fig: Any) -> None:
        """The live (γ, inflow parameter) marker of a parameter diagram; a click sets it.

        The legend (moved beside the frame) shows a static twin of the marker: a legend
        entry of the live marker would repaint the whole figure on every slider step.
        """
        from bokeh.events import Tap

        c = self.controls
        y = self.inflow_param
        self.src_marker = ColumnDataSource({"gamma": [c.gamma], y: [getattr(c, y)]})
        style = dict(size=16, fill_color="#1f4e9c", line_color="white", line_width=2)
        live(fig.scatter("gamma", y, source=self.src_marker, **style))
        fig.scatter([np.nan], [np.nan], legend_label="current", **style)
        fig.add_layout(fig.legend[0], "right")
        fig.on_event(Tap, self._on_tap)

    def _on_tap(self, event: Any) -> None:
        """A click on the parameter diagram sets γ and the inflow parameter."""
        if event.x is None or event.y is None:
            return
        self.controls.param.update(
            gamma=round(float(np.clip(event.x, 0.0, 1.0)), 3),
            **{self.inflow_param: round(float(np.clip(event.y, 0.0, 1.0)), 3)},
        )

    def _update_current_point(self) -> None:
        c, y = self.controls, self.inflow_param
        set_data(self.src_marker, {"gamma": [float(c.gamma)], y: [float(getattr(c, y))]})

    # -- keys ----------------------------------------------------------------------------
    def key(self) -> tuple[Any, ...]:
        """The rounded cache key of the current solution."""
        c = self.controls
        return (
            self.problem,
            rounded(getattr(c, self.inflow_param)),
            rounded(c.Sr),
            c.family,
            rounded(c.gamma),
        )

    def solution(self) -> Solution:
        """The current exact solution on the drawn ξ window (memoised)."""
        return cached_solution(*self.key(), self._xi_end)

    def _window(self, natural_end: float, reframe: bool = False) -> float | None:
        """The drawn ξ window: steady while the solution's own domain end stays inside it.

        A slider step then leaves the ξ axis of both solution plots where it was, so the
        browser repaints only their live (overlay) content; the window is refitted when the
        domain end leaves ``[XI_KEEP·W, W]``, and framed tightly (:data:`XI_FRAME`) on
        ``reframe`` (a preset or a change of structure).
        """
        W = self._xi_end
        if reframe:
            W = rounded(natural_end * XI_FRAME)
        elif W is None or not (XI_KEEP * W <= natural_end <= W):
            W = rounded(natural_end * XI_HEADROOM)
        self._xi_end = W
        return W

    # -- construction --------------------------------------------------------------------
    def _build(self) -> None:
        self._build_extra()
        # ψ and z span [0, 1]; the ξ axis is the steady window of :meth:`_window`
        fxi = _solution_figure(
            r"$$(\xi, \psi)$$: characteristics, shocks, fans",
            r"$$\xi$$ (downstream, dimensionless)",
            r"$$\psi$$ (streamfunction, dimensionless)",
        )
        self.field_xi = FieldLayer(fxi, contours=False, codes=True)  # with its colour bar
        self.field_xi.renderer.glyph.global_alpha = 0.5
        kinds = ("shock", "semi-shock", "fan-edge", "characteristic", "boundary")
        self.feat_xi = MergedFeatureLayer(fxi, kinds=kinds)
        self.pts_xi = PointLayer(fxi)
        fxz = _solution_figure(
            r"Physical $$(x, z)$$: concentration $$\phi$$",
            r"$$x$$ (downstream, dimensionless)",
            r"$$z$$ (height, dimensionless)",
        )
        self.field_xz = FieldLayer(fxz, codes=True, contours=False)
        self.feat_xz = MergedFeatureLayer(fxz, kinds=("iso-line", *kinds), legend=False)
        self.pts_xz = PointLayer(fxz)
        # pinned states (thin grey dashed), drawn under the live curves
        self.pins_xi, self.pins_xz = PinLayer(fxi), PinLayer(fxz)
        for layer in (self.field_xi, self.feat_xi, self.pts_xi):
            layer.make_live()
        for layer in (self.field_xz, self.feat_xz, self.pts_xz):
            layer.make_live()
        # the (ξ, ψ) legend (static twins of the line styles) sits above the frame, where no
        # live line passes under it: painted once, not on every slider step
        legend_above(fxi, ncols=2)  # two columns, two rows: fits the narrowest (phone) figure
        self.xi_ranges = (FittedRange(fxi.x_range, pad=0.0), FittedRange(fxz.x_range, pad=0.0))
        self._xi_end: float | None = None
        self._prefetch_token: object = None
        self._prefetch_prev: dict[str, float] = {}
        self.fig_xi, self.fig_xz = fxi, fxz
        # D_r > 0: diffusive contours over (x, z) and a station's profile (hidden at D_r = 0)
        self.diffusion = DiffusionLayer(fxz)
        self.figures.extend([fxi, fxz, self.diffusion.figure])
        self.line_layers = [self.feat_xi, self.feat_xz]
        self.structure_md = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))
        self._last: dict[str, Any] = {}
        self._init_drag()
        stem = self.problem
        self.downloads = pn.FlexBox(
            csv_download(self._csv_xi, f"{stem}_xi_psi_lines.csv", "(ξ, ψ) lines (CSV)"),
            csv_download(self._csv_xz, f"{stem}_x_z_field.csv", "(x, z) field φ (CSV)"),
            csv_download(self._csv_points, f"{stem}_points.csv", "named points (CSV)"),
            *self.extra_downloads(),
        )

    def extra_downloads(self) -> list[Any]:
        return []

    # -- pins (compare states) -------------------------------------------------------------
    #: the kinds of lines that a pin keeps (the structure; not the characteristics)
    PIN_KINDS = ("shock", "semi-shock", "fan-edge")

    def pin_label(self) -> str:
        """The parameters of the current state, as a pin's label."""
        c = self.controls
        sym = {"phi0": "φ₀", "psiA": "ψ_A"}.get(self.inflow_param, self.inflow_param)
        return (
            f"γ = {fmt(c.gamma, 3)}, {sym} = {fmt(getattr(c, self.inflow_param), 3)}, "
            f"S_r = {fmt(c.Sr, 3)}"
        )

    def pin(self) -> None:
        """Keep the current structure lines (both plots) and the scene's curve, labelled."""
        label = self.pin_label()
        for layer, feat in ((self.pins_xi, self.feat_xi), (self.pins_xz, self.feat_xz)):
            lines = feat.lines_by_kind()
            xs = [x for k in self.PIN_KINDS for x in lines[k]["xs"]]
            ys = [y for k in self.PIN_KINDS for y in lines[k]["ys"]]
            names = [n for k in self.PIN_KINDS for n in lines[k]["name"]]
            layer.add(label, xs, ys, names)
        self.pin_extra(label)

    def pin_extra(self, label: str) -> None:
        """Pin the scene's own curve (ξ_F, ξ_C/ξ_B)."""

    def clear_pins(self) -> None:
        """Remove every pin of every figure."""
        for layer in self.pin_layers():
            layer.clear()

    def pin_layers(self) -> list[PinLayer]:
        return [self.pins_xi, self.pins_xz]

    # -- updates -------------------------------------------------------------------------
    def update(self, changed: set[str]) -> None:
        # the solution on the current ξ window; a new window only when its own domain end
        # (``default_xi_end``) left the window (cached_solution raises ValueError naming
        # the parameter on bad input)
        key = (*self.key(), self._xi_end)
        sol = cached_solution(*key)
        # a preset or a new structure frames the figures as in the paper
        reframe = self.reframe or sol.structure != getattr(self, "_structure", sol.structure)
        self._structure = sol.structure
        W = self._window(float(sol.default_xi_end or sol.domain[1]), reframe)
        if key[-1] != W:
            key = (*self.key(), W)
            sol = cached_solution(*key)
        for r in self.xi_ranges:
            r.fit(0.0, W, force=reframe)
        c = self.controls
        spec = profile_spec(c.profile, rounded(c.alpha), rounded(c.beta))
        n = int(self.n_characteristics)
        xi_key = (*key, n)
        if self._last.get("xi") != xi_key:
            d = cached_xi_plot(*xi_key)
            self.feat_xi.update(d["lines"])
            self.pts_xi.update(_copy(d["points"]))
            self.field_xi.update(d["raster"])
            self._last["xi"] = xi_key
        nx, nz = self._raster_shape()
        xz_key = (*key, n, spec, nx, nz)
        if self._last.get("xz") != xz_key:
            cached_profile(spec)  # validates α/β before anything is drawn
            d = cached_xz_plot(*xz_key)
            self.feat_xz.update(d["lines"])
            self.pts_xz.update(_copy(d["points"]))
            self.field_xz.update(d["raster"])
            if self._last.get("xz_spec") != spec:
                # a TeX title becomes a new model on every assignment (and repaints the whole
                # figure): set it only when the profile changed
                self.fig_xz.title.text = (
                    rf"Physical $$(x, z)$$: $$\phi$$ for the {spec} velocity profile"
                )
                self._last["xz_spec"] = spec
            self._last["xz"] = xz_key
        self._update_diffusion(key, spec, (nx, nz) == (int(self.raster_nx), int(self.raster_nz)))
        self._update_current_point()
        self._update_extra(sol, changed)
        self.set_text(self.structure_md, self._summary(sol))
        self._sol = sol
        self._schedule_prefetch(changed, (nx, nz) == (int(self.raster_nx), int(self.raster_nz)))

    def _update_diffusion(self, key: tuple[Any, ...], spec: str, full: bool) -> None:
        """The D_r > 0 overlay (nothing computed or drawn at D_r = 0); coarser while dragging."""
        Dr = rounded(PARAMETERS["Dr"].check(self.controls.Dr))  # ValueError names D_r
        if Dr == 0.0:
            self.diffusion.clear()
            return
        self.diffusion_result = self.diffusion.update(key, Dr, spec, rounded(self.station), full)

    # -- prefetch ------------------------------------------------------------------------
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
        cached_xi_plot(*key, W, n)
        cached_xz_plot(*key, W, n, spec, int(self.raster_nx), int(self.raster_nz))

    def _raster_shape(self) -> tuple[int, int]:
        """Full resolution, or the fast path while a slider is being dragged.

        Updates arriving less than :data:`~.drag.DRAG_INTERVAL` apart (a drag) draw the (x, z)
        field at half resolution; a timeout redraws it at full resolution once the drag pauses.
        Outside a server (tests, benchmarks of the full path) the full shape is always used.
        """
        full = (int(self.raster_nx), int(self.raster_nz))
        if not self._drag_update():
            return full
        return max(full[0] // 2, 20), max(full[1] // 2, 10)

    def _refined(self, doc: Any) -> None:
        """The drag has paused (:meth:`_refine`): redraw at full resolution, if shown."""
        if self.active:
            self._last_update_time = 0.0
            in_session(doc, self.refresh, {"raster"})

    def _summary(self, sol: Solution) -> str:
        label = self.structure_names.get(sol.structure, sol.structure)
        rows = self.values_rows(sol)
        table = "| quantity | value |\n|---|---|\n" + "\n".join(f"| {a} | {b} |" for a, b in rows)
        return f'#### Structure: {label}\n\n`structure = "{sol.structure}"`\n\n{table}'

    # -- CSV -----------------------------------------------------------------------------
    def _header(self) -> str:
        c = self.controls
        return (
            f"{self.problem} inflow, {self.inflow_param} = {getattr(c, self.inflow_param)}, "
            f"Sr = {c.Sr}, flux {c.family} gamma = {c.gamma}, profile "
            f"{profile_spec(c.profile, c.alpha, c.beta)}"
        )

    def _csv_xi(self) -> str:
        """The (ξ, ψ) curves at every node the solution has (the plot draws a subset)."""
        cols: dict[str, list[Any]] = {"group": [], "curve": [], "name": [], "x": [], "y": []}
        lines = plots.feature_lines(self.solution())
        chars = cached_characteristics(*self.key(), self._xi_end, int(self.n_characteristics))
        lines["characteristic"] = plots.lines_of(chars, None)
        for kind, data in lines.items():
            part = plots.multiline_to_columns(data, kind)
            for k in cols:
                cols[k].extend(part[k])
        cols["xi"] = cols.pop("x")
        cols["psi"] = cols.pop("y")
        return plots.columns_to_csv(cols, header=self._header())

    def _csv_xz(self) -> str:
        d = dict(self.field_xz.source.data)
        sol = self.solution()
        prof = cached_profile(
            profile_spec(
                self.controls.profile, rounded(self.controls.alpha), rounded(self.controls.beta)
            )
        )
        raster = plots.field_raster(sol, prof, int(self.raster_nx), int(self.raster_nz))
        del d
        return plots.columns_to_csv(plots.raster_to_columns(raster), header=self._header())

    def _csv_points(self) -> str:
        sol = self.solution()
        c = self.controls
        prof = cached_profile(profile_spec(c.profile, rounded(c.alpha), rounded(c.beta)))
        names = sorted(sol.points)
        xi = [float(sol.points[k][0]) for k in names]
        psi = [float(sol.points[k][1]) for k in names]
        z = [float(v) for v in prof.z_of_psi(np.asarray(psi))] if names else []
        return plots.columns_to_csv(
            {"point": names, "xi": xi, "psi": psi, "x": xi, "z": z}, header=self._header()
        )

    # -- layout --------------------------------------------------------------------------
    def common_sidebar(self) -> list[Any]:
        c = self.controls
        self.profile_widgets = profile_sliders(c)  # α, β only for their profile
        return [
            self.preset,
            slider(c, "gamma"),
            slider(c, self.inflow_param),
            slider(c, "Sr"),
            slider(c, "Dr", format="0[.]0000"),
            slider(self, "station"),
            selector(c, "profile"),
            self.profile_widgets["alpha"],
            self.profile_widgets["beta"],
            selector(c, "family"),
            pn.widgets.IntSlider.from_param(
                self.param.n_characteristics, sizing_mode="stretch_width"
            ),
            pin_buttons(self),
        ]

    def sidebar(self) -> list[Any]:
        return self.common_sidebar()

    def main(self) -> Any:
        return pn.Column(
            self.alert,
            figure_grid(
                [
                    pn.pane.Markdown(self.explanation, sizing_mode="stretch_width"),
                    pn.Column(self.structure_md, self.downloads, sizing_mode="stretch_width"),
                ],
                min_px=420,
            ),
            figure_grid(
                [self.diffusion.pane if f is self.diffusion.figure else f for f in self.figures]
            ),
            sizing_mode="stretch_width",
        )
