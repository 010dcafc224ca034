"""Normally graded inflow scene (Gajjar & Gray 2014, J. Fluid Mech. 757, part 2 §6).

The (γ, ψ_A) diagram of fig. 11 with the transition curve (6.26) (click to choose a point),
the (ξ, ψ) diagram of fig. 10, the physical (x, z) field of fig. 13 for the chosen velocity
profile, and the ratio ξ_C/ξ_B of (6.28)–(6.29) with the estimator of γ from a measured ratio
(§6.3: a normalised ratio 1.86 gives γ ≈ 0.46, (6.31)–(6.32)).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource, Label, Span

from segcore.flux import takes_gamma
from segcore.solution import Solution

from .. import plots
from ..figures import (
    FittedRange,
    PinLayer,
    button_style,
    caption,
    csv_download,
    legend_above,
    live,
    set_data,
)
from ..params import APP_PARAMETERS, scene_problem, widget_param
from ..theme import errata_note
from .base import slider
from .cache import cached_flux, rounded, shared_cache
from .inflow_common import (
    InflowScene,
    curve_figure,
    diagram_figure,
    mark_paper_cases,
    shade_regions,
)

__all__ = ["GradedScene", "transition_diagram", "ratio_curve"]

_EXPLANATION = r"""
### Normally graded inflow

Small particles lie above large ones at the inflow, φ(0, ψ) = 1 for ψ ≥ ψ_A and 0 below (6.1).
A fan centred at A, $$\psi = \psi_A - S_r F'(\phi)\,\xi$$ (6.2), separates them; the first small
particle reaches the base at

$$\xi_B = \frac{\psi_A}{S_r F'(0)} \qquad (6.3)$$

and the first large particle reaches the surface at $$\xi_C = -\frac{1-\psi_A}{S_r F'(1)}$$ (6.4)
for a convex F, or at $$\xi_C = -\frac{1-\psi_A}{S_r F'(\phi_C)}$$ (6.13) after a semi-shock AC
for a non-convex one. Their ratio

$$\frac{\xi_C}{\xi_B} = \frac{1}{1-\gamma}\,\frac{1-\psi_A}{\psi_A} \quad (\gamma \le 1/2), \qquad \frac{\xi_C}{\xi_B} = 4\gamma\,\frac{1-\psi_A}{\psi_A} \quad (\gamma \gt 1/2)$$

((6.28), (6.29)) measures the asymmetry: the estimator below inverts it. Below the curve (6.26) a semi-shock DE
with a non-centred fan appears (fig. 10c). **Click the diagram** to pick (γ, ψ_A).
"""


@shared_cache(16)
def transition_diagram(family: str, n: int = 201) -> dict[str, Any]:
    """The fig. 11 boundary ψ_A(γ): (6.26) for the cubic, φ_F = φ_D otherwise."""
    from segcore.inflow.graded import transition_curve, transition_psiA

    g = np.linspace(0.0, 1.0, n)
    if family == "cubic":
        curve = np.asarray(transition_curve(g), dtype=float)
    else:
        vals = []
        for gi in g:  # one flux per γ, not a loop over evaluation points
            v = transition_psiA(flux=cached_flux(family, float(round(gi, 6))))
            vals.append(np.nan if v is None else v)
        curve = np.asarray(vals, dtype=float)
    top = np.where(np.isfinite(curve), np.clip(curve, 0.0, 1.0), 0.0)
    nonconvex = np.isfinite(curve)
    return {
        "gamma": g,
        "psiA": curve,
        "c_top": top,
        "b_bottom": np.where(nonconvex, top, 1.0),
        "zero": np.zeros_like(g),
        "one": np.ones_like(g),
        "a_top": np.where(nonconvex, 0.0, 1.0),
    }


@shared_cache(8)
def _normalised_ratio(family: str, n: int) -> np.ndarray:
    """−F′(0)/F′(1 or φ_C) against γ: (6.28)/(6.29) at ψ_A = 1/2, where (1−ψ_A)/ψ_A = 1."""
    from segcore.inflow.graded import ratio_xiC_xiB

    g = np.linspace(0.0, 1.0, n)
    out = np.array([ratio_xiC_xiB(0.5, flux=cached_flux(family, float(round(gi, 6)))) for gi in g])
    out.setflags(write=False)
    return out


@shared_cache(64)
def ratio_curve(family: str, psiA: float, n: int = 201) -> dict[str, Any]:
    """ξ_C/ξ_B of (6.28)/(6.29) against γ at fixed ψ_A (closed form through F′).

    ψ_A enters only through the factor (1−ψ_A)/ψ_A, so the γ curve is computed once per
    flux family and scaled.
    """
    g = np.linspace(0.0, 1.0, n)
    fam = family if takes_gamma(family) else "cubic"
    base = _normalised_ratio(fam, n)
    return {"gamma": g, "ratio": base * ((1.0 - psiA) / psiA), "normalised": base.copy()}


#: ψ_A of §6.3 (z_A = 0.7, exponential profile β = 3.3, via (4.2); erratum 3: not 0.374).
PSI_A_63 = 0.3475


#: (bottom, top, label) columns of the regions of fig. 11 (the structures of fig. 10).
_DIAGRAM_REGIONS = (
    ("zero", "a_top", "(a) convex"),
    ("b_bottom", "one", "(b) single shock BF"),
    ("zero", "c_top", "(c) semi-shock DE + fan"),
)


class GradedScene(InflowScene):
    """Figs 10, 11 and 13 of part 2 and the §6.3 estimator, live."""

    ratio = widget_param(scene_problem("graded")["ratio"])
    normalised = widget_param(APP_PARAMETERS["normalised"])
    station = widget_param(scene_problem("graded")["station"])

    problem = "graded"
    inflow_param = "psiA"
    watch = ("gamma", "psiA", "Sr", "Dr", "profile", "alpha", "beta", "family")
    local_watch = ("n_characteristics", "ratio", "normalised", "station")
    url_parameters = ("ratio", "normalised", "station")
    own_params = scene_problem("graded")
    explanation = _EXPLANATION
    structure_names = {
        "convex": "convex flux: fan and two shocks (fig. 10a)",
        "nonconvex-shock": "semi-shock AC, single shock BF (fig. 10b)",
        "nonconvex-semi-shock": "semi-shock AC and semi-shock DE with a non-centred fan (fig. 10c)",
    }
    presets = {
        "Fig. 10a: γ = 0.35, ψ_A = 0.5, S_r = 0.5": {
            "family": "cubic",
            "gamma": 0.35,
            "psiA": 0.5,
            "Sr": 0.5,
        },
        "Fig. 10b: γ = 0.65, ψ_A = 0.5, S_r = 0.5": {
            "family": "cubic",
            "gamma": 0.65,
            "psiA": 0.5,
            "Sr": 0.5,
        },
        "Fig. 10c: γ = 0.9, ψ_A = 0.5, S_r = 0.5": {
            "family": "cubic",
            "gamma": 0.9,
            "psiA": 0.5,
            "Sr": 0.5,
        },
        "Fig. 11: (γ, ψ_A) diagram, γ = 0.65, ψ_A = 0.5": {
            "family": "cubic",
            "gamma": 0.65,
            "psiA": 0.5,
        },
        "Fig. 13a: Bagnold, γ = 0.35, ψ_A = 0.5, S_r = 0.5": {
            "family": "cubic",
            "gamma": 0.35,
            "psiA": 0.5,
            "Sr": 0.5,
            "profile": "bagnold",
        },
        "Fig. 13b: Bagnold, γ = 0.65, ψ_A = 0.5, S_r = 0.5": {
            "family": "cubic",
            "gamma": 0.65,
            "psiA": 0.5,
            "Sr": 0.5,
            "profile": "bagnold",
        },
        "Fig. 13c: Bagnold, γ = 0.9, ψ_A = 0.5, S_r = 0.5": {
            "family": "cubic",
            "gamma": 0.9,
            "psiA": 0.5,
            "Sr": 0.5,
            "profile": "bagnold",
        },
        "§6.3: ratio 1.86 (normalised), exponential β = 3.3, ψ_A = 0.3475": {
            "family": "cubic",
            "gamma": 0.46,
            "psiA": 0.3475,
            "profile": "exponential",
            "beta": 3.3,
            "ratio": 1.86,
            "normalised": True,
        },
    }

    # -- diagram and ratio plot ------------------------------------------------------------
    def _build_extra(self) -> None:
        self._build_diagram()
        self._build_ratio()
        self.figures.extend([self.fig_diag, self.fig_ratio])
        self._build_estimator()

    def _build_diagram(self) -> None:
        """The (γ, ψ_A) diagram of fig. 11: regions (a)–(c), the transition curve (6.26)."""
        f = diagram_figure(
            r"$$(\gamma, \psi_A)$$ diagram — click to choose  (fig. 11)",
            r"$$\psi_A$$ (interface height, dimensionless)",
        )
        self.src_diag = ColumnDataSource(transition_diagram("cubic"))
        shade_regions(f, self.src_diag, _DIAGRAM_REGIONS)
        f.line("gamma", "psiA", source=self.src_diag, line_color="#111111", line_width=2.5)
        f.add_layout(
            Span(
                location=0.5,
                dimension="height",
                line_color="#111111",
                line_width=1.5,
                line_dash="dashed",
            )
        )
        f.add_layout(Label(x=0.66, y=0.08, text="(6.26)", text_font_size="11pt"))
        mark_paper_cases(f, [0.35, 0.65, 0.9], [0.5, 0.5, 0.5], "figs 10, 13")
        self.add_current_point(f)
        self.fig_diag = f

    def _build_ratio(self) -> None:
        """ξ_C/ξ_B against γ (6.28)–(6.29), the solution's ratio and the estimator's lines."""
        g = curve_figure(
            r"$$\xi_C/\xi_B$$ against $$\gamma$$ and the $$\gamma$$ estimator  (6.28)–(6.29)",
            r"$$\gamma$$ (dimensionless)",
            r"$$\xi_C/\xi_B$$ (dimensionless)",
        )
        # room above: the curve's top rises with ψ_A (~3 % of its span per step)
        self.ratio_range = FittedRange(g.y_range, pad=0.05, shrink=0.6, headroom=(0.0, 0.1))
        self.src_ratio = ColumnDataSource({"gamma": [], "ratio": [], "normalised": []})
        curve = dict(line_color="#111111", line_width=3)
        r_ratio = g.line("gamma", "ratio", source=self.src_ratio, **curve)
        self.src_ratio_now = ColumnDataSource({"gamma": [], "ratio": []})
        diamond = dict(size=13, marker="diamond", fill_color="#1f4e9c", line_color="white")
        r_now = g.scatter("gamma", "ratio", source=self.src_ratio_now, **diamond)
        # the legend, above the frame, shows static twins: nothing live passes under it and a
        # slider step does not repaint it
        g.line([np.nan], [np.nan], legend_label="(6.28)/(6.29) at current ψ_A", **curve)
        g.scatter([np.nan], [np.nan], legend_label="solution: ξ_C/ξ_B", **diamond)
        self.span_measured = Span(
            location=1.0, dimension="width", line_color="#c0560f", line_width=2, line_dash="dashed"
        )
        self.span_estimate = Span(
            location=0.5, dimension="height", line_color="#c0560f", line_width=2, line_dash="dashed"
        )
        g.add_layout(self.span_measured)
        g.add_layout(self.span_estimate)
        legend_above(g)
        self.pins_ratio = PinLayer(g)
        live(r_ratio, r_now, self.span_measured, self.span_estimate)
        self.fig_ratio = g

    def _build_estimator(self) -> None:
        """The estimate of γ from a measured ratio (§6.3) and the button that applies it."""
        self.estimate_md = pn.pane.Markdown("", sizing_mode="stretch_width")
        self.apply_button = pn.widgets.Button(
            **caption(pn.widgets.Button, "Set γ to the estimate"),
            **button_style(pn.widgets.Button, "primary"),
            sizing_mode="stretch_width",
        )
        self.apply_button.on_click(self._apply_estimate)
        self._estimate: float | None = None

    def pin_extra(self, label: str) -> None:
        d = self.src_ratio.data
        self.pins_ratio.add(label, [d["gamma"]], [d["ratio"]], ["ξ_C/ξ_B"])

    def pin_layers(self) -> list[Any]:
        return [*super().pin_layers(), self.pins_ratio]

    def _apply_estimate(self, *_: Any) -> None:
        if self._estimate is not None:
            self.controls.gamma = round(self._estimate, 4)

    def _update_extra(self, sol: Solution, changed: set[str]) -> None:
        from segcore.inflow.graded import gamma_from_ratio

        c = self.controls
        if self.gate("diag", [self.fig_diag], changed) & {"family", "*"}:
            set_data(self.src_diag, transition_diagram(c.family))
        pa = rounded(c.psiA)
        xb, xc = sol.values.get("xi_B"), sol.values.get("xi_C")
        # the ratio figure out of view keeps its picture (redrawn when it comes back: the
        # same comparisons then); the estimator's text below follows every change
        shown = self.shows(self.fig_ratio)
        if not shown:
            scale = (1.0 - pa) / pa if 0.0 < pa < 1.0 else None
        elif 0.0 < pa < 1.0:
            d = ratio_curve(c.family, pa)
            set_data(self.src_ratio, d)
            scale = (1.0 - pa) / pa
            # the axis holds the curve and the measured ratio, and stays put while ψ_A moves
            raw = float(self.ratio) * (scale if self.normalised else 1.0)
            r = np.asarray(d["ratio"], dtype=float)
            r = np.append(r[np.isfinite(r)], raw if np.isfinite(raw) else [])
            if r.size:
                self.ratio_range.fit(float(r.min()), float(r.max()))
        else:
            set_data(self.src_ratio, {"gamma": [], "ratio": [], "normalised": []})
            scale = None
        ok = xb is not None and xc is not None and xb > 0
        if shown:
            set_data(
                self.src_ratio_now,
                {
                    "gamma": [float(c.gamma)] if ok else [],
                    "ratio": [float(xc / xb)] if ok else [],
                },
            )
        # the estimator (§6.3): errors here concern only the estimator, not the solution
        self._estimate = None
        if scale is None:
            self.set_text(self.estimate_md, "The estimator needs 0 < ψ_A < 1.")
            self.span_estimate.visible = self.span_measured.visible = False
            return
        try:
            est = gamma_from_ratio(self.ratio, pa, normalised=self.normalised)
        except ValueError as exc:
            self.set_text(self.estimate_md, f"⚠ {exc}")
            self.span_estimate.visible = self.span_measured.visible = False
            return
        self._estimate = float(est)
        raw = self.ratio * scale if self.normalised else self.ratio
        self.span_measured.location = float(raw)
        self.span_estimate.location = float(est)
        self.span_estimate.visible = self.span_measured.visible = True
        text = (
            f"**Estimated γ = {est:.3f}** from ξ_C/ξ_B = {raw:.4g} at ψ_A = {pa:g} "
            f"(normalised ratio {raw / scale:.4g})."
        )
        if abs(pa - PSI_A_63) < 5e-4:
            text += "\n\n" + errata_note(
                "ψ_A = 0.3475 differs from the thesis: the exponential profile (6.30) with "
                "β = 3.3 maps z_A = 0.7 to 0.3475 under (4.2), not to the printed 0.374 "
                "(erratum 3)"
            )
        self.set_text(self.estimate_md, text)

    def values_rows(self, sol: Solution) -> list[tuple[str, str]]:
        v = sol.values

        def f(x: Any) -> str:
            return "—" if x is None else f"{float(x):.4f}"

        xb, xc = v.get("xi_B"), v.get("xi_C")
        rows = [
            ("ξ_B (6.3)", f(xb)),
            ("ξ_C (6.4)/(6.13)", f(xc)),
            ("ξ_C/ξ_B", f(xc / xb) if xb and xc is not None else "—"),
            ("ξ_F", f(v.get("xi_F"))),
            ("φ_F (6.9)", f(v.get("phi_F"))),
            ("φ_C, φ_D", f"{f(v.get('phi_C'))}, {f(v.get('phi_D'))}"),
        ]
        pts = ", ".join(f"{k} ({p[0]:.3f}, {p[1]:.3f})" for k, p in sorted(sol.points.items()))
        rows.append(("points (ξ, ψ)", pts))
        return rows

    # -- CSV and layout --------------------------------------------------------------------
    def extra_downloads(self) -> list[Any]:
        return [
            csv_download(
                self._csv_diag,
                "graded_transition_curve.csv",
                "fig. 11 curve (CSV)",
                before=self.draw_all,
            ),
            csv_download(
                self._csv_ratio, "graded_ratio.csv", "ξ_C/ξ_B (CSV)", before=self.draw_all
            ),
        ]

    def _csv_diag(self) -> str:
        d = self.src_diag.data
        return plots.columns_to_csv(
            {"gamma": d["gamma"], "psiA_transition": d["psiA"]},
            header="fig. 11 boundary (6.26), part 2",
        )

    def _csv_ratio(self) -> str:
        d = self.src_ratio.data
        return plots.columns_to_csv(
            dict(d), header=f"xi_C/xi_B (6.28)-(6.29) at psiA = {self.controls.psiA}"
        )

    def sidebar(self) -> list[Any]:
        est = pn.Card(
            slider(self, "ratio"),
            pn.widgets.Checkbox.from_param(self.param.normalised),
            self.estimate_md,
            self.apply_button,
            title="Estimate γ from a measured ξ_C/ξ_B (§6.3)",
            sizing_mode="stretch_width",
        )
        return [*self.common_sidebar(), est]
