"""Cone scene: radial spreading and the onset of fingering (part 5 of Gajjar's thesis).

Steady axisymmetric theory §5.3 — h(r), ū(r), Fr(r) of (5.59)–(5.60) with h_stop and h_start
(erratum 2); r_crit(Q) of (5.63) against Table B with the fit r_crit = kQ + e and
h_crit = (2πkU₀)^{−2/5} (erratum 1); the number of fingers against Q (fig. 5.11); a plan view
of the cone; and the time-dependent axisymmetric depth-averaged model of §5.4 run in a
background thread (progress, cancel; newer parameters supersede a stale run) and animated.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource, Span, Whisker

from segcore.cone.data import load_channel_widths, load_fingering_runs
from segcore.cone.fits import cone_fit
from segcore.cone.material import Material, table_a_material
from segcore.cone.simulation import ConeSimConfig, ConeSimResult
from segcore.cone.steady import SteadyCone

from ..figures import FittedRange, fit_extent, live, make_figure
from ..theme import errata_note, fmt
from . import cone_plots as cp
from .base import Scene, slider
from .cone_open import OPEN_PRESETS, ConeOpenViews
from .cone_sim_view import PLAN_RIM_MM, ConeSimViews
from .declared import own_parameters
from .runner import BoundedCache
from .solver_common import add_glyphs, quantity_table
from .stale import StaleMarks

__all__ = ["ConeScene"]

_A = table_a_material()


#: Styles of the steady theory (5.59)–(5.60), the Table B points and the fits of Table B.
_THEORY = {"line_width": 3, "color": "#111111"}
_TABLE_B = {"size": 7, "color": "#333333", "legend_label": "Table B"}
_FIT = {"line_dash": "dashed", "line_width": 2, "color": "#111111"}


_EXPLANATION = r"""
### Spreading on a cone and the onset of fingering

At leading order the flow is locally a steady chute flow with a Bagnold profile (5.53), so
$$\bar u = U_0 h^{3/2}$$ with $$U_0 = \tfrac{2I_\zeta}{5d}\sqrt{\nu g\cos\zeta}$$ (5.57). Mass
balance $$Q/2\pi = r\bar u h$$ (5.58) gives $$h = (Q_0/U_0)^{2/5} r^{-2/5}$$ (5.59a): the layer
thins as it spreads. If fingering starts at a critical height, $$Q = 2\pi U_0 h_{crit}^{5/2}
r_{crit}$$ (5.63); the fitted slope k of Table B gives $$h_{crit} = (2\pi k U_0)^{-2/5}$$
(erratum 1), close to $$h_{start}$$. The simulation solves (5.73)–(5.74) with ∂_θ = 0 and
reports where the layer first thins below h_start. Radii are read as plan-view radii, as the
printed (5.58) implies and as the overhead photographs of Table B measure.
"""


class ConeScene(StaleMarks, ConeOpenViews, ConeSimViews, own_parameters("cone"), Scene):
    """Steady theory, Tables B–C and the axisymmetric simulation of part 5."""

    auto_run = param.Boolean(False, label="re-run the simulation when parameters change")

    _material_names = ("zeta", "zeta1", "zeta2", "zeta3", "L_mm", "d_mm", "beta_f", "nu")
    _sim_names = ("Q", "r0_mm", "sim_T", "sim_n", *_material_names)
    local_watch = (*_sim_names, "frame", *ConeOpenViews._open_names)
    #: The sliders that redraw at once (the steady theory); the others only feed a run
    live_sliders = ("Q", *_material_names)
    gates_view = True
    explanation = _EXPLANATION
    presets = {
        "Fig. 5.10: run 64 (Q = 28.1 cm³/s), Table A": {"Q": 28.1},
        "Fig. 5.2: run 30 (Q = 11.93 cm³/s)": {"Q": 11.93},
        "Fig. 5.2: run 52 (Q = 23.48 cm³/s)": {"Q": 23.48},
        **OPEN_PRESETS,
    }

    # -- construction ------------------------------------------------------------------
    def _build(self) -> None:
        self.runs = load_fingering_runs()
        self.widths = load_channel_widths()
        self._fits = BoundedCache(max_items=16)
        self.result: ConeSimResult | None = None
        self.sim_points: dict[float, float] = {}  # Q → simulated r_thin (mm), bounded below
        self._build_steady()
        self._build_rcrit()
        self._build_sim()
        self._build_plan()
        self._build_open()
        self.figures = [
            self.fig_h,
            self.fig_u,
            self.fig_Fr,
            self.fig_rc,
            self.fig_fingers,
            self.fig_sim,
            self.fig_front,
            self.fig_plan,
            *self.open_figures,
        ]
        self.summary = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))

    def _build_steady(self) -> None:
        """h, ū and Fr of the steady theory (5.59)–(5.60): live lines over fitted axes.

        What moves with a slider is drawn on the overlay level over axes the server fits
        with hysteresis (:class:`~app.figures.FittedRange`), so a step repaints only the
        overlay; each legend entry is a static twin of its live glyph.
        """
        self.src_steady = ColumnDataSource({"r": [], "h": [], "u": [], "Fr": []})
        fitted = {"x_range": (0.0, 1.0), "y_range": (0.0, 1.0)}
        f = make_figure(
            r"Thickness $$h(r)$$  (5.59a)", r"$$r$$ from the apex (mm)", r"$$h$$ (mm)", **fitted
        )
        self.span_stop = Span(
            location=_A.h_stop * 1e3, dimension="width", line_dash="dashed", line_color="#c0392b"
        )
        self.span_start = Span(location=_A.h_start * 1e3, dimension="width", line_dash="dotted",
                               line_color="#1f4e9c", line_width=2)  # fmt: skip
        f.add_layout(self.span_stop)
        f.add_layout(self.span_start)
        self.src_hmarks = ColumnDataSource({"r": [], "h": [], "label": []})
        marks = dict(size=9, color="#1f4e9c")
        live(
            f.line("r", "h", source=self.src_steady, **_THEORY),
            f.scatter("r", "h", source=self.src_hmarks, **marks),
            self.span_stop,
            self.span_start,
        )
        f.line([np.nan], [np.nan], legend_label="steady theory", **_THEORY)
        f.scatter([np.nan], [np.nan], legend_label="r_crit (h_start), r_stop (h_stop)", **marks)
        self.fig_h = f
        self.fig_u = make_figure(
            r"Depth-averaged velocity $$\bar u(r)$$  (5.59b)",
            r"$$r$$ (mm)",
            r"$$\bar u$$ (mm/s)",
            **fitted,
        )
        live(self.fig_u.line("r", "u", source=self.src_steady, **_THEORY))
        self.fig_Fr = make_figure(
            r"Froude number $$Fr(r)$$  (5.60)", r"$$r$$ (mm)", r"$$Fr$$ (dimensionless)", **fitted
        )
        self.span_beta = Span(
            location=_A.beta, dimension="width", line_dash="dashed", line_color="#c0392b"
        )
        self.fig_Fr.add_layout(self.span_beta)
        live(self.fig_Fr.line("r", "Fr", source=self.src_steady, **_THEORY), self.span_beta)
        self.steady_ranges = {
            k: (FittedRange(g.x_range, pad=0.02), FittedRange(g.y_range, pad=0.02))
            for k, g in (("h", f), ("u", self.fig_u), ("Fr", self.fig_Fr))
        }

    def _build_rcrit(self) -> None:
        """r_crit against Q (fig. 5.10): Table B, the fit kQ + e, the theory, the current Q."""
        self.src_tableB = ColumnDataSource(cp.table_b_columns(self.runs))
        f = make_figure(
            r"Critical radius $$r_{crit}$$ against $$Q$$  (fig. 5.10, (5.63))",
            r"$$Q$$ (cm³/s)",
            r"$$r_{crit}$$ (mm)",
            x_range=(0.0, 1.0),
            y_range=(0.0, 1.0),
        )
        f.add_layout(
            Whisker(source=self.src_tableB, base="Q", lower="lo", upper="hi", line_color="#777777")
        )
        add_glyphs(f, self.src_tableB, ("scatter", "Q", "r_crit", _TABLE_B))
        self.src_fit = ColumnDataSource({"Q": [], "r": [], "lo": [], "hi": []})
        self.src_th_start = ColumnDataSource({"Q": [], "r": []})
        self.src_th_crit = ColumnDataSource({"Q": [], "r": []})
        start = dict(line_width=2, color="#1f4e9c")
        crit = dict(line_width=1.5, color="#1f4e9c", line_dash="dotted")
        live(
            f.varea("Q", "lo", "hi", source=self.src_fit, fill_alpha=0.15, fill_color="#333333"),
            f.line("Q", "r", source=self.src_fit, **_FIT),
            f.line("Q", "r", source=self.src_th_start, **start),
            f.line("Q", "r", source=self.src_th_crit, **crit),
        )
        f.line([np.nan], [np.nan], legend_label="fit kQ + e", **_FIT)
        f.line([np.nan], [np.nan], legend_label="steady theory, h_start", **start)
        f.line([np.nan], [np.nan], legend_label="steady theory, h_crit", **crit)
        self.src_simpred = ColumnDataSource({"Q": [], "r": []})
        add_glyphs(f, self.src_simpred, ("scatter", "Q", "r", dict(
            size=10, marker="diamond", color="#d35400",
            legend_label="simulation r(h < h_start)")))  # fmt: skip
        self.src_Qnow = ColumnDataSource({"Q": [], "r": []})
        live(f.scatter("Q", "r", source=self.src_Qnow, size=12, marker="star", color="#1f4e9c"))
        f.legend.location = "top_left"
        self.fig_rc = f
        self._build_fingers()

    def _build_fingers(self) -> None:
        g = make_figure(
            r"Number of fingers against $$Q$$  (fig. 5.11)",
            r"$$Q$$ (cm³/s)",
            "fingers (count)",
            x_range=(0.0, 1.0),
            y_range=(0.0, 1.0),
        )
        add_glyphs(g, self.src_tableB, ("scatter", "Q", "n_fingers", _TABLE_B))
        self.src_tableC = ColumnDataSource({"Q": self.widths.Q_cm3s, "n": self.widths.n_channels})
        add_glyphs(g, self.src_tableC, ("scatter", "Q", "n", dict(
            size=7, marker="triangle", color="#888888",
            legend_label="Table C developed channels")))  # fmt: skip
        self.src_fingers = ColumnDataSource({"Q": [], "n": []})
        live(g.line("Q", "n", source=self.src_fingers, **_FIT))
        g.line([np.nan], [np.nan], legend_label="fit", **_FIT)
        g.legend.location = "top_left"
        self.fig_fingers = g
        self.q_ranges = {
            k: (FittedRange(h.x_range, pad=0.02), FittedRange(h.y_range, pad=0.02))
            for k, h in (("rc", self.fig_rc), ("fingers", g))
        }

    def fit_q_ranges(self) -> None:
        """Fit the axes of figs 5.10 and 5.11 to everything they draw (the points of Tables
        B and C, the fits, the theory, the simulated radii, the current Q)."""
        cols = {
            "rc": [
                (self.src_tableB, "Q", ("lo", "hi", "r_crit")),
                (self.src_fit, "Q", ("lo", "hi", "r")),
                (self.src_th_start, "Q", ("r",)),
                (self.src_th_crit, "Q", ("r",)),
                (self.src_simpred, "Q", ("r",)),
                (self.src_Qnow, "Q", ("r",)),
            ],
            "fingers": [
                (self.src_tableB, "Q", ("n_fingers",)),
                (self.src_tableC, "Q", ("n",)),
                (self.src_fingers, "Q", ("n",)),
            ],
        }
        for name, parts in cols.items():
            xs = [np.asarray(src.data[x], dtype=float) for src, x, _ in parts]
            ys = [np.asarray(src.data[y], dtype=float) for src, _, ycols in parts for y in ycols]
            fit_extent(self.q_ranges[name][0], xs, self.reframe)
            fit_extent(self.q_ranges[name][1], ys, self.reframe)

    # -- the simulation's figures: stale while a run is not done (app.scenes.stale) ---------
    def stale_figures(self) -> list[Any]:
        return [self.fig_sim, self.fig_front, self.fig_plan]

    def result_label(self, result: Any) -> str:
        return f"Q = {fmt(result.config.Q * 1e6, 4)} cm³/s"

    # -- helpers -----------------------------------------------------------------------
    def material(self) -> Material:
        """The scene's material (raises ValueError naming a bad parameter)."""
        return Material.from_degrees(
            self.zeta,
            self.zeta1,
            self.zeta2,
            self.zeta3,
            self.L_mm,
            self.d_mm,
            self.beta_f,
            self.nu,
        )

    def fit(self, m: Material) -> Any:
        key = tuple(
            round(float(getattr(m, k)), 12)
            for k in ("zeta", "zeta1", "zeta2", "zeta3", "L", "d", "beta", "nu")
        )
        hit = self._fits.get(key)
        if hit is None:
            hit = cone_fit(None, m)
            self._fits.put(key, hit)
        return hit

    def config(self) -> ConeSimConfig:
        """The simulation set by the sliders (validated)."""
        self.check_own()  # the declared ranges (segcore.params, explorer/cone): a bounded cost
        if not (np.isfinite(self.Q) and self.Q > 0):
            raise ValueError(f"Q must be a positive flux in (0, inf) cm³/s, got {self.Q}")
        return ConeSimConfig(
            Q=self.Q * 1e-6,
            t_end=float(self.sim_T),
            n=int(self.sim_n),
            material=self.material(),
            r0=self.r0_mm * 1e-3,
            R=PLAN_RIM_MM * 1e-3,
            dt_out=max(float(self.sim_T) / 100.0, 0.05),
        )

    # -- updates -----------------------------------------------------------------------
    def update(self, changed: set[str]) -> None:
        m = self.material()
        if not (np.isfinite(self.Q) and self.Q > 0):
            raise ValueError(f"Q must be a positive flux in (0, inf) cm³/s, got {self.Q}")
        material = set(self._material_names)
        # each group of figures draws the changes it missed once it is in view (Scene.gate)
        refit = bool(self.gate("fit", [self.fig_rc, self.fig_fingers], changed) & material)
        if refit:
            fit = self.fit(m)
            lines = cp.fit_lines(fit, m)
            self.src_fit.data = lines["fit"]
            self.src_th_start.data = lines["theory_start"]
            self.src_th_crit.data = lines["theory_crit"]
            self.src_fingers.data = cp.fingers_columns(fit)
        if changed & material:
            self.span_stop.location = m.h_stop * 1e3
            self.span_start.location = m.h_start * 1e3
            self.span_beta.location = m.beta
        if changed & ({"Q", "view"} | material):
            refit |= self._update_steady(m, changed)
        if refit:  # figs 5.10 and 5.11 drew something: their axes follow, once per update
            self.fit_q_ranges()
        if changed & {"frame"} and self.result is not None:
            self._show_frame(self.result, self.frame)
        if changed & set(self._sim_names) and (self.auto_run or self.runner.running):
            self.run_simulation()
        self._update_open(changed)

    def _update_steady(self, m: Material, changed: set[str] | None = None) -> bool:
        """The steady theory at Q in the figures in view, and the summary table; whether the
        current Q's marker of fig. 5.10 moved."""
        changed = {"Q"} if changed is None else changed
        moved = {"Q", *self._material_names}
        s = SteadyCone(self.Q * 1e-6, m)
        rc, rs = s.r_crit() * 1e3, s.r_stop() * 1e3
        steady_figs = [self.fig_h, self.fig_u, self.fig_Fr]  # they share this source
        cols = None
        if self.gate("steady", steady_figs, changed) & moved:
            cols = cp.steady_columns(self.Q, m)
            self.src_steady.data = cols
            r = np.asarray(cols["r"], dtype=float)
            for name, (xr, yr) in self.steady_ranges.items():
                y = [np.asarray(cols[name], dtype=float)]
                if name == "h":  # the marks r_crit (h_start) and r_stop (h_stop) too
                    y.append(np.asarray([m.h_start * 1e3, m.h_stop * 1e3]))
                fit_extent(xr, [r], self.reframe)
                fit_extent(yr, y, self.reframe)
        if self.gate("steady_sim", [self.fig_sim], changed) & moved:  # its grey steady line
            cols = cols or cp.steady_columns(self.Q, m)
            self.src_steady_sim.data = {"r": cols["r"], "h": cols["h"]}
            self.fit_sim_ranges(self.reframe)
        if self.gate("hmarks", [self.fig_h], changed) & moved:
            self.src_hmarks.data = {
                "r": [rc, rs],
                "h": [m.h_start * 1e3, m.h_stop * 1e3],
                "label": ["r_crit", "r_stop"],
            }
        fit = self.fit(m)
        marker = bool(self.gate("Qnow", [self.fig_rc], changed) & moved)
        if marker:
            self.src_Qnow.data = {"Q": [self.Q], "r": [rc]}
        if self.gate("plan", [self.fig_plan], changed) & moved:
            if self.result is None:
                r = np.linspace(self.r0_mm, min(rs, PLAN_RIM_MM), 200)
                self._plan(r, np.asarray(s.h(r * 1e-3)) * 1e3, m)
            else:
                self._circles(m)
        hc = fit.h_crit
        rows = [
            ("U₀ (5.57)", f"{m.U0:.1f} m^-1/2 s^-1"),
            ("h_stop, h_start (erratum 2)", f"{m.h_stop * 1e3:.3f}, {m.h_start * 1e3:.3f} mm"),
            (
                "k, e (fit of Table B)",
                f"{fit.r_crit.slope:.3f} mm/(cm³/s), {fit.r_crit.offset:.1f} mm",
            ),
            ("h_crit = (2πkU₀)^-2/5", f"{hc * 1e3:.3f} mm"),
            ("r_crit (5.63) with h_start / h_crit", f"{rc:.1f} / {s.r_crit(hc) * 1e3:.1f} mm"),
            ("fit kQ + e at this Q", f"{float(fit.r_crit(self.Q)):.1f} mm"),
            ("r where h = h_stop (Fr = β)", f"{rs:.1f} mm"),
        ]
        self.set_text(  # in its own message after the plots (a table relays the page out)
            self.summary,
            quantity_table(rows)
            + "\n\n"
            + errata_note(
                f"h_crit = {fmt(hc * 1e3, 4)} mm differs from the thesis: (5.64) is printed "
                "as (2πkU₀)^{2/5} with 1.10 mm; (5.63) gives the exponent −2/5 (erratum 1)"
            ),
        )
        return marker

    # -- layout ------------------------------------------------------------------------
    def sidebar(self) -> list[Any]:
        mat = pn.Card(
            *[slider(self, n) for n in self._material_names],
            title="Material (Table A)",
            collapsed=True,
            sizing_mode="stretch_width",
        )
        sim = pn.Card(
            slider(self, "r0_mm"),
            slider(self, "sim_T"),
            pn.widgets.EditableIntSlider.from_param(
                self.param.sim_n, start=50, end=800, step=10, sizing_mode="stretch_width"
            ),
            pn.widgets.Checkbox.from_param(self.param.auto_run),
            title="Simulation",
            collapsed=False,
            sizing_mode="stretch_width",
        )
        return [self.preset, slider(self, "Q"), mat, sim, self.open_card()]

    def main(self) -> Any:
        # the buttons wrap on a narrow column: no button overlaps another
        controls = self.run_controls(self.run_button, self.sweep_button, self.cancel_button,
                                     extra=[self.player], wrap=True)  # fmt: skip
        return self.run_page([self.summary, controls])
