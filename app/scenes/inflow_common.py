"""Shared machinery of the two inflow scenes (Gajjar & Gray 2014, part 2 §§5–6).

Both scenes show the same pair of solution plots — the (ξ, ψ) characteristics diagram
(figs 7 and 10 of part 2) and the physical (x, z) concentration field for the chosen velocity
profile (fig. 13, via the inverse of the map (4.2)) — next to a problem-specific parameter
diagram and a problem-specific curve.  The solutions, their plotted lines and their rasters
are memoised in bounded LRU caches keyed by rounded parameters (:mod:`.inflow_cache`); the
figure helpers are in :mod:`.inflow_figures`, the CSV downloads and pins in
:mod:`.inflow_export`, the arrow-key prefetch in :mod:`.inflow_prefetch`.  Their public names
are importable from here as well.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource

from segcore.params import PARAMETERS
from segcore.solution import Solution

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
    set_data,
)
from ..tuning import PromptIntSlider
from .base import Scene, pin_buttons, profile_sliders, selector, slider
from .cache import cached_profile, rounded
from .drag import DragRefine
from .inflow_cache import (
    CHAR_POINTS,
    FEATURE_POINTS,
    LINE_TOLERANCE,
    SOLVERS,
    XI_FRAME,
    XI_HEADROOM,
    XI_KEEP,
    _copy,
    cached_characteristics,
    cached_solution,
    cached_xi_plot,
    cached_xz_plot,
)
from .inflow_diffusion import DiffusionLayer
from .inflow_export import InflowExport
from .inflow_figures import (
    REGION_COLOURS,
    curve_figure,
    diagram_figure,
    mark_paper_cases,
    shade_regions,
    solution_figure,
)
from .inflow_prefetch import PREFETCH, PREFETCH_DELAY_MS, InflowPrefetch

#: How the (x, z) figure's title names a velocity profile (the others by their code name).
_PROFILE_NAMES = {"bagnold": "Bagnold", "plug": "plug-flow"}

__all__ = [
    "InflowScene",
    "cached_solution",
    "cached_xi_plot",
    "cached_xz_plot",
    "SOLVERS",
    "CHAR_POINTS",
    "FEATURE_POINTS",
    "LINE_TOLERANCE",
    "PREFETCH",
    "PREFETCH_DELAY_MS",
    "REGION_COLOURS",
    "XI_FRAME",
    "XI_HEADROOM",
    "XI_KEEP",
    "cached_characteristics",
    "curve_figure",
    "diagram_figure",
    "mark_paper_cases",
    "shade_regions",
]


class InflowScene(InflowPrefetch, InflowExport, DragRefine, Scene):
    """Common base of the homogeneous and normally graded scenes."""

    problem: ClassVar[str] = ""
    #: The control holding the inflow parameter (``phi0`` or ``psiA``).
    inflow_param: ClassVar[str] = ""
    structure_names: ClassVar[dict[str, str]] = {}

    n_characteristics = param.Integer(24, bounds=(0, 80), step=1, label="characteristics drawn")
    raster_nx = param.Integer(400, bounds=(20, 2000), precedence=-1)
    raster_nz = param.Integer(200, bounds=(10, 1000), precedence=-1)

    local_watch = ("n_characteristics", "station")
    url_parameters = ("station",)
    gates_view = True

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
        self.fig_marker = fig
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
        if not self.shows(self.fig_marker):
            return  # set when the diagram comes into view (the same comparison then)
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
        domain end leaves ``[XI_KEEP·W, W]``.  On ``reframe`` it is framed anew: at a page
        load with the headroom of a refit, after a preset or a change of structure tightly
        (:data:`XI_FRAME`), as in the paper.
        """
        W = self._xi_end
        if reframe:
            W = rounded(natural_end * (XI_HEADROOM if self.frame_room else XI_FRAME))
        elif W is None or not (XI_KEEP * W <= natural_end <= W):
            W = rounded(natural_end * XI_HEADROOM)
        self._xi_end = W
        return W

    # -- construction --------------------------------------------------------------------
    def _build(self) -> None:
        self._build_extra()
        # ψ and z span [0, 1]; the ξ axis is the steady window of :meth:`_window`
        fxi = solution_figure(
            r"$$(\xi, \psi)$$: characteristics, shocks, fans",
            r"$$\xi$$ (downstream, dimensionless)",
            r"$$\psi$$ (streamfunction, dimensionless)",
        )
        self.field_xi = FieldLayer(fxi, contours=False, codes=True)  # with its colour bar
        self.field_xi.renderer.glyph.global_alpha = 0.5
        kinds = ("shock", "semi-shock", "fan-edge", "characteristic", "boundary")
        self.feat_xi = MergedFeatureLayer(fxi, kinds=kinds)
        self.pts_xi = PointLayer(fxi)
        fxz = solution_figure(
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
        # D_r > 0: diffusive contours over (x, z) and a station's profile (empty at D_r = 0)
        self.diffusion = DiffusionLayer(fxz)
        self.figures.extend([fxi, fxz, self.diffusion.figure])
        self.line_layers = [self.feat_xi, self.feat_xz]
        self.structure_md = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))
        self._last: dict[str, Any] = {}
        self._init_drag()
        stem = self.problem
        self.downloads = pn.FlexBox(
            csv_download(
                self._csv_xi, f"{stem}_xi_psi_lines.csv", "(ξ, ψ) lines (CSV)", before=self.draw_all
            ),
            csv_download(
                self._csv_xz, f"{stem}_x_z_field.csv", "(x, z) field φ (CSV)", before=self.draw_all
            ),
            csv_download(
                self._csv_points, f"{stem}_points.csv", "named points (CSV)", before=self.draw_all
            ),
            *self.extra_downloads(),
        )

    def extra_downloads(self) -> list[Any]:
        return []

    # -- updates -------------------------------------------------------------------------
    def update(self, changed: set[str]) -> None:
        # the solution on the current ξ window; a new window only when its own domain end
        # (``default_xi_end``) left the window (cached_solution raises ValueError naming
        # the parameter on bad input)
        key = (*self.key(), self._xi_end)
        sol = cached_solution(*key)
        # a page load, a preset or a new structure frames the figures anew (_window)
        reframe = self.reframe or sol.structure != getattr(self, "_structure", sol.structure)
        self._structure = sol.structure
        W = self._window(float(sol.default_xi_end or sol.domain[1]), reframe)
        if key[-1] != W:
            key = (*self.key(), W)
            sol = cached_solution(*key)
        for r in self.xi_ranges:
            r.fit(0.0, W, force=reframe, room=self.frame_room)
        c = self.controls
        spec = profile_spec(c.profile, rounded(c.alpha), rounded(c.beta))
        n = int(self.n_characteristics)
        xi_key = (*key, n)
        # a figure out of the browser's window keeps its last picture (its key stays behind,
        # so it is redrawn when it comes into view: Scene.set_in_view)
        if self._last.get("xi") != xi_key and self.shows(self.fig_xi):
            d = cached_xi_plot(*xi_key)
            self.feat_xi.update(d["lines"])
            self.pts_xi.update(_copy(d["points"]))
            self.field_xi.update(d["raster"])
            self._last["xi"] = xi_key
        nx, nz = self._raster_shape()
        xz_key = (*key, n, spec, nx, nz)
        cached_profile(spec)  # validates α/β before anything is drawn
        if self._last.get("xz") != xz_key and self.shows(self.fig_xz):
            d = cached_xz_plot(*xz_key)
            self.feat_xz.update(d["lines"])
            self.pts_xz.update(_copy(d["points"]))
            self.field_xz.update(d["raster"])
            if self._last.get("xz_profile") != c.profile:
                # a new title is typeset anew (TeX) and repaints the whole figure: it names
                # the profile's kind, set when the kind changes; its α or β is on its slider
                name = _PROFILE_NAMES.get(c.profile, c.profile)
                self.fig_xz.title.text = (
                    rf"Physical $$(x, z)$$: $$\phi$$ for the {name} velocity profile"
                )
                self._last["xz_profile"] = c.profile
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
        if not self.shows(self.fig_xz, self.diffusion.figure):
            return  # drawn when the (x, z) figure comes into view
        self.diffusion_result = self.diffusion.update(key, Dr, spec, rounded(self.station), full)

    def _raster_shape(self) -> tuple[int, int]:
        """Full resolution, or half of it while a slider is being dragged (:mod:`.drag`).

        The release of the slider redraws at full resolution (:meth:`_refined`).  Outside a
        server (tests, benchmarks of the full path) the full shape is always used.
        """
        full = (int(self.raster_nx), int(self.raster_nz))
        if not self._drag_update():
            return full
        return max(full[0] // 2, 20), max(full[1] // 2, 10)

    def _refined(self, doc: Any) -> None:
        """The slider was released after a drag: redraw at full resolution, if shown."""
        if self.active:
            in_session(doc, self.refresh, {"raster"})

    def _summary(self, sol: Solution) -> str:
        label = self.structure_names.get(sol.structure, sol.structure)
        rows = self.values_rows(sol)
        table = "| quantity | value |\n|---|---|\n" + "\n".join(f"| {a} | {b} |" for a, b in rows)
        return f'#### Structure: {label}\n\n`structure = "{sol.structure}"`\n\n{table}'

    # -- layout --------------------------------------------------------------------------
    def common_sidebar(self) -> list[Any]:
        c = self.controls
        self.profile_widgets = profile_sliders(c)  # α, β only for their profile
        return self.drag_sliders(
            [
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
                PromptIntSlider.from_param(
                    self.param.n_characteristics,
                    step=self.param.n_characteristics.step,
                    sizing_mode="stretch_width",
                ),
                pin_buttons(self),
            ]
        )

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
