"""Homogeneous inflow scene (Gajjar & Gray 2014, J. Fluid Mech. 757, part 2 §5).

The (γ, φ₀) phase diagram of fig. 8 (click to choose a point), the (ξ, ψ) characteristics
diagram of fig. 7 with shocks, semi-shocks and fan edges, the physical (x, z) concentration
for the chosen velocity profile, and the complete-segregation distance ξ_F(φ₀) of fig. 9
((5.4), (5.13), i.e. (5.14) for the cubic) with the intermediate distance ξ_E (5.8).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import param
from bokeh.models import ColumnDataSource, Label

from segcore.flux import takes_gamma
from segcore.solution import Solution

from .. import plots
from ..figures import FittedRange, PinLayer, csv_download, live, set_data
from ..params import scene_problem, widget_param
from .cache import cached_flux, rounded, shared_cache
from .inflow_common import (
    InflowScene,
    curve_figure,
    diagram_figure,
    mark_paper_cases,
    shade_regions,
)

__all__ = ["HomogeneousScene", "phase_diagram", "xi_F_family"]

_EXPLANATION = r"""
### Homogeneous inflow

A homogeneous mixture of concentration φ₀ enters at ξ = 0 (part 2, (5.1)) and segregates under

$$\frac{\partial\phi}{\partial\xi} + \frac{\partial}{\partial\psi}\big(-S_r F(\phi)\big) = 0 .$$

Small particles collect below shock AF, $$\psi_{AF} = S_r \frac{F(\phi_0)}{1-\phi_0}\,\xi$$ (5.2), large ones
above BF, $$\psi_{BF} = 1 - S_r\frac{F(\phi_0)}{\phi_0}\,\xi$$ (5.3). Segregation is complete at

$$\xi_F = \frac{\phi_0(1-\phi_0)}{S_r F(\phi_0)} \quad (\phi_0 \le \phi_D),$$

$$\xi_F = \frac{\phi_0}{-S_r F'(1)} \quad (\phi_0 \gt \phi_D)$$

((5.4) and (5.13); (5.14) for the cubic).

For a non-convex flux and φ_D < φ₀ < φ_inf the lower shock becomes a semi-shock with an adjacent
fan (fig. 7b); for φ₀ ≥ φ_inf it is a pure fan (fig. 7c). **Click the phase diagram** to pick (γ, φ₀).
"""


@shared_cache(16)
def phase_diagram(family: str, n: int = 201) -> dict[str, Any]:
    """Fig. 8 boundaries φ_D(γ), φ_inf(γ) (from segcore), with region bands for shading."""
    from segcore.inflow.homogeneous_curves import phase_diagram_curves

    fam = family if takes_gamma(family) else "cubic"
    g = np.linspace(0.0, 1.0, n)
    d = phase_diagram_curves(g, fam)
    pD = np.where(np.isfinite(d["phi_D"]), np.clip(d["phi_D"], 0, 1), 1.0)
    pinf = np.where(np.isfinite(d["phi_inf"]), np.clip(d["phi_inf"], 0, 1), 1.0)
    return {
        "gamma": g,
        "phi_D": d["phi_D"],
        "phi_inf": d["phi_inf"],
        "band_a_top": pD,
        "band_b_top": pinf,
        "zero": np.zeros_like(g),
        "one": np.ones_like(g),
        "family": fam,
    }


@shared_cache(64)
def xi_F_family(family: str, gamma: float, Sr: float, n: int = 201) -> dict[str, Any]:
    """ξ_F(φ₀) and ξ_E(φ₀) of fig. 9 for one flux (from segcore.inflow.homogeneous_curves)."""
    from segcore.inflow.homogeneous_curves import xi_F_curve

    p = np.linspace(0.0, 1.0, n)
    d = xi_F_curve(p, Sr, flux=cached_flux(family, gamma))
    xF = np.asarray(d["xi_F"], dtype=float)
    xE = np.asarray(d["xi_E"], dtype=float)
    return {
        "phi0": p,
        "xi_F": np.where(np.isfinite(xF), xF, np.nan),
        "xi_E": np.where(np.isfinite(xE), xE, np.nan),
        "phi_D": d.get("phi_D"),
        "xi_F_at_phi_D": d.get("xi_F_at_phi_D"),
    }


_REFERENCE_GAMMAS = (
    (0.0, "quadratic (γ = 0)", {"line_color": "#9a9a9a", "line_width": 2.5}),
    (0.35, "γ = 0.35", {"line_color": "#222222", "line_width": 2, "line_dash": "dashed"}),
    (0.65, "γ = 0.65", {"line_color": "#222222", "line_width": 2}),
    (0.9, "γ = 0.9", {"line_color": "#222222", "line_width": 2, "line_dash": "dashdot"}),
)


#: (bottom, top, label) columns of the regions of fig. 8 (the structures of fig. 7).
_PHASE_REGIONS = (
    ("zero", "band_a_top", "(a) three shocks"),
    ("band_a_top", "band_b_top", "(b) semi-shock + fan"),
    ("band_b_top", "one", "(c) fan"),
)
#: the black circles of fig. 9 (φ₀ = φ_D)
_CIRCLE = {"size": 9, "color": "#111111"}
#: Headroom of the ξ_F and ξ_E axes (fig. 9 and its inset) above the curves, as a fraction
#: of their span: ξ_F grows by ~12 % per γ step of 0.01 near γ = 0.9, so a step up from the
#: loaded state stays inside (a refit repaints the whole figure); nothing below: they start at 0.
XI_ROOM = (0.0, 0.15)


class HomogeneousScene(InflowScene):
    """Figs 7, 8 and 9 of part 2, live."""

    problem = "homogeneous"
    inflow_param = "phi0"
    watch = ("gamma", "phi0", "Sr", "Dr", "profile", "alpha", "beta", "family")
    station = widget_param(scene_problem("homogeneous")["station"])
    # segcore draws n // 4 characteristics from each of the four families of fig. 7
    # (homogeneous_characteristics.py): the slider steps by 4, so every step draws anew
    n_characteristics = param.Integer(24, bounds=(0, 80), step=4, label="characteristics drawn")
    own_params = scene_problem("homogeneous")
    explanation = _EXPLANATION
    structure_names = {
        "three-shock": "three shocks (fig. 7a)",
        "semi-shock-fan": "semi-shock with an adjacent fan (fig. 7b)",
        "fan": "rarefaction fan (fig. 7c)",
    }
    presets = {
        "Fig. 7a: γ = 0.9, φ₀ = 0.08, S_r = 0.5 (three shocks)": {
            "family": "cubic",
            "gamma": 0.9,
            "phi0": 0.08,
            "Sr": 0.5,
        },
        "Fig. 7b: γ = 0.9, φ₀ = 0.50, S_r = 0.5 (semi-shock + fan)": {
            "family": "cubic",
            "gamma": 0.9,
            "phi0": 0.5,
            "Sr": 0.5,
        },
        "Fig. 7c: γ = 0.9, φ₀ = 0.65, S_r = 0.5 (as captioned)": {
            "family": "cubic",
            "gamma": 0.9,
            "phi0": 0.65,
            "Sr": 0.5,
        },
        "Fig. 7c structure: γ = 0.9, φ₀ = 0.8 ≥ φ_inf (pure fan)": {
            "family": "cubic",
            "gamma": 0.9,
            "phi0": 0.8,
            "Sr": 0.5,
        },
        "Fig. 8: phase diagram, γ = 0.9, φ₀ = 0.5": {"family": "cubic", "gamma": 0.9, "phi0": 0.5},
        "Fig. 9: ξ_F(φ₀) curves, S_r = 0.5 (γ = 0.65)": {
            "family": "cubic",
            "gamma": 0.65,
            "phi0": 0.5,
            "Sr": 0.5,
        },
        "Fig. 7b in physical space, Bagnold profile": {
            "family": "cubic",
            "gamma": 0.9,
            "phi0": 0.5,
            "Sr": 0.5,
            "profile": "bagnold",
        },
    }

    # -- the phase diagram and ξ_F curves --------------------------------------------------
    def _build_extra(self) -> None:
        self._build_phase()
        self._build_reference_curves()
        self._build_current_curves(self.fig_xiF)
        self.figures.extend([self.fig_phase, self.fig_xiF, self.fig_xiE])

    def _build_phase(self) -> None:
        """The (γ, φ₀) phase diagram of fig. 8: regions (a)–(c), φ_D (3.9), φ_inf (3.5)."""
        f = diagram_figure(
            r"$$(\gamma, \phi_0)$$ phase diagram — click to choose  (fig. 8)",
            r"$$\phi_0$$ (inflow concentration, dimensionless)",
        )
        self.src_phase = ColumnDataSource(
            {k: v for k, v in phase_diagram("cubic").items() if k != "family"}
        )
        shade_regions(f, self.src_phase, _PHASE_REGIONS)
        f.line("gamma", "phi_D", source=self.src_phase, line_color="#111111", line_width=2.5)
        f.line(
            "gamma",
            "phi_inf",
            source=self.src_phase,
            line_color="#111111",
            line_width=2.5,
            line_dash="dashed",
        )
        f.add_layout(Label(x=0.8, y=0.02, text="φ_D (3.9)", text_font_size="11pt"))
        f.add_layout(Label(x=0.62, y=0.76, text="φ_inf (3.5)", text_font_size="11pt"))
        mark_paper_cases(f, [0.9, 0.9, 0.9], [0.08, 0.5, 0.65], "fig. 7 (a–c)")
        self.add_current_point(f)
        self.fig_phase = f

    def _build_reference_curves(self) -> None:
        """ξ_F(φ₀) of fig. 9 and ξ_E(φ₀) (5.8) of its inset for the paper's fluxes."""
        g = curve_figure(
            r"Complete-segregation distance $$\xi_F(\phi_0)$$  (fig. 9)",
            r"$$\phi_0$$ (dimensionless)",
            r"$$\xi_F,\ \xi_E$$ (dimensionless)",
        )
        self.xiF_range = FittedRange(g.y_range, pad=0.03, shrink=0.6, headroom=XI_ROOM)
        # fig. 9 inset: ξ_E(φ₀) (5.8) of the same fluxes, in the same styles
        h = curve_figure(
            r"Inset of fig. 9: intermediate distance $$\xi_E(\phi_0)$$  (5.8)",
            r"$$\phi_0$$ (dimensionless)",
            r"$$\xi_E$$ (dimensionless)",
            height=360,  # its legend takes two rows: the frame keeps an aspect of ~0.4
        )
        self.xiE_range = FittedRange(h.y_range, pad=0.03, shrink=0.6, headroom=XI_ROOM)
        # the reference curves move with S_r: live (overlay level), with static twins in
        # the legends, so an S_r step repaints the overlays only (under fitted axes)
        self.src_ref = {}
        for gam, label, style in _REFERENCE_GAMMAS:
            src = ColumnDataSource({"phi0": [], "xi_F": [], "xi_E": []})
            live(g.line("phi0", "xi_F", source=src, **style),
                 h.line("phi0", "xi_E", source=src, **style))  # fmt: skip
            for fig in (g, h):
                fig.line([np.nan], [np.nan], legend_label=label, **style)
            self.src_ref[gam] = src
        # the black circles of fig. 9: where ξ_F changes form (φ₀ = φ_D, (5.14))
        self.src_ref_circles = ColumnDataSource({"phi0": [], "xi_F": []})
        live(g.scatter("phi0", "xi_F", source=self.src_ref_circles, **_CIRCLE))
        g.scatter([np.nan], [np.nan], legend_label="φ₀ = φ_D", **_CIRCLE)
        self.fig_xiF, self.fig_xiE = g, h

    def _build_current_curves(self, g: Any) -> None:
        """The current flux's ξ_F, ξ_E and φ_D circle, and the solution's ξ_F, on fig. 9."""
        self.src_cur = ColumnDataSource({"phi0": [], "xi_F": [], "xi_E": []})
        cur_F = {"line_color": "#c0560f", "line_width": 3.5}
        cur_E = {"line_color": "#c0560f", "line_width": 2, "line_dash": "dotted"}
        r_cur = g.line("phi0", "xi_F", source=self.src_cur, **cur_F)
        r_curE = g.line("phi0", "xi_E", source=self.src_cur, **cur_E)
        # the legend (moved above the frame, on the primary canvas) shows static twins of
        # the live curves: an entry of a live curve repaints the whole figure on each step
        g.line([np.nan], [np.nan], legend_label="current γ: ξ_F", **cur_F)
        g.line([np.nan], [np.nan], legend_label="current γ: ξ_E (5.8)", **cur_E)
        self.src_circles = ColumnDataSource({"phi0": [], "xi_F": []})
        r_circ = g.scatter("phi0", "xi_F", source=self.src_circles, **_CIRCLE)
        self.src_now = ColumnDataSource({"phi0": [], "xi": [], "label": []})
        diamond = dict(size=13, marker="diamond", fill_color="#1f4e9c", line_color="white")
        r_now = g.scatter("phi0", "xi", source=self.src_now, **diamond)
        self.pins_xiF = PinLayer(g)
        live(r_cur, r_curE, r_circ, r_now)

    def pin_extra(self, label: str) -> None:
        d = self.src_cur.data
        self.pins_xiF.add(label, [d["phi0"]], [d["xi_F"]], ["ξ_F"])

    def pin_layers(self) -> list[Any]:
        return [*super().pin_layers(), self.pins_xiF]

    def _update_extra(self, sol: Solution, changed: set[str]) -> None:
        c = self.controls
        phase = self.gate("phase", [self.fig_phase], changed)
        if phase & {"family", "*"}:
            d = phase_diagram(c.family)
            set_data(self.src_phase, {k: v for k, v in d.items() if k != "family"})
        # fig. 9 and its inset share the reference curves; the current ones are fig. 9's;
        # a figure out of view is drawn when it comes back
        Sr = rounded(c.Sr)
        ref = self.gate("xiF_ref", [self.fig_xiF, self.fig_xiE], changed)
        if ref & {"Sr", "family", "*"} or (ref and len(self.src_ref[0.0].data["phi0"]) == 0):
            self._update_reference_curves(Sr)
        if not self.shows(self.fig_xiF):
            return
        cur = xi_F_family(c.family, rounded(c.gamma), Sr)
        set_data(self.src_cur, {"phi0": cur["phi0"], "xi_F": cur["xi_F"], "xi_E": cur["xi_E"]})
        top = [
            np.nanmax(np.asarray(src.data["xi_F"], dtype=float), initial=0.0)
            for src in (*self.src_ref.values(), self.src_cur)
        ]
        self.xiF_range.fit(
            0.0, float(max(top)) if max(top) > 0 else 1.0, force=self.reframe, room=self.frame_room
        )
        pD, xD = cur["phi_D"], cur["xi_F_at_phi_D"]
        set_data(
            self.src_circles,
            {
                "phi0": [] if pD is None else [pD],
                "xi_F": [] if xD is None else [xD],
            },
        )
        xF = sol.values.get("xi_F")
        set_data(
            self.src_now,
            {
                "phi0": [float(c.phi0)] if xF is not None else [],
                "xi": [float(xF)] if xF is not None else [],
                "label": ["ξ_F"] if xF is not None else [],
            },
        )

    def _update_reference_curves(self, Sr: float) -> None:
        """ξ_F and ξ_E (5.8) of the paper's fluxes at ``Sr``, with the circles φ₀ = φ_D."""
        c = self.controls
        fam = c.family if takes_gamma(c.family) else "cubic"
        circles: dict[str, list[float]] = {"phi0": [], "xi_F": []}
        for gam, src in self.src_ref.items():
            d = xi_F_family("quadratic" if gam == 0.0 else fam, gam, Sr)
            set_data(src, {"phi0": d["phi0"], "xi_F": d["xi_F"], "xi_E": d["xi_E"]})
            if d["phi_D"] is not None and d["xi_F_at_phi_D"] is not None:
                circles["phi0"].append(float(d["phi_D"]))
                circles["xi_F"].append(float(d["xi_F_at_phi_D"]))
        set_data(self.src_ref_circles, circles)
        e = np.concatenate([np.asarray(v.data["xi_E"], float) for v in self.src_ref.values()])
        e = e[np.isfinite(e)]  # the quadratic has no point E
        self.xiE_range.fit(
            0.0, float(e.max()) if e.size else 1.0, force=self.reframe, room=self.frame_room
        )

    def values_rows(self, sol: Solution) -> list[tuple[str, str]]:
        v = sol.values

        def f(x: Any) -> str:
            return "—" if x is None else f"{float(x):.4f}"

        rows = [
            (
                "ξ_F (complete segregation)",
                f(v.get("xi_F")) if v.get("xi_F") is not None else "∞ (F′(1) = 0)",
            ),
            ("ψ_F", f(v.get("psi_F"))),
            ("ξ_E (5.8)", f(v.get("xi_E"))),
            ("φ_D (3.9)", f(v.get("phi_D"))),
            ("φ_inf (3.5)", f(v.get("phi_inf"))),
            ("image point φ₀°", f(v.get("phi_image"))),
        ]
        pts = ", ".join(f"{k} ({p[0]:.3f}, {p[1]:.3f})" for k, p in sorted(sol.points.items()))
        rows.append(("points (ξ, ψ)", pts))
        return rows

    # -- CSV -------------------------------------------------------------------------------
    def extra_downloads(self) -> list[Any]:
        return [
            csv_download(
                self._csv_phase,
                "homogeneous_phase_diagram.csv",
                "phase diagram (CSV)",
                before=self.draw_all,
            ),
            csv_download(
                self._csv_xiF,
                "homogeneous_xi_F.csv",
                "ξ_F(φ₀) curves (CSV)",
                before=self.draw_all,
            ),
        ]

    def _csv_phase(self) -> str:
        d = dict(self.src_phase.data)
        return plots.columns_to_csv(
            {k: d[k] for k in ("gamma", "phi_D", "phi_inf")}, header="fig. 8 boundaries, part 2"
        )

    def _csv_xiF(self) -> str:
        cols: dict[str, Any] = {"phi0": self.src_cur.data["phi0"]}
        for gam, src in self.src_ref.items():
            cols[f"xi_F_gamma_{gam:g}"] = src.data["xi_F"]
        cols[f"xi_F_gamma_{self.controls.gamma:g}"] = self.src_cur.data["xi_F"]
        cols[f"xi_E_gamma_{self.controls.gamma:g}"] = self.src_cur.data["xi_E"]
        return plots.columns_to_csv(cols, header=f"fig. 9, part 2, Sr = {self.controls.Sr}")
