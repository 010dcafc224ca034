"""The figures of the flux scene (Gajjar & Gray 2014, J. Fluid Mech. 757, part 2, figs 3–4).

What :class:`~.flux.FluxScene` draws into: (a) F(φ) of fig. 3a with the quadratic (2.14) and
the probe chords of fig. 7b of part 4, (b) −F(φ) of fig. 3b with the semi-shock chords and
φ_inf (3.5), (c) the segregation velocities |w^l|, |w^s| (3.1) of fig. 4 with its points
A, B, C and the axis of the large-particle concentration 1 − φ.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from bokeh.models import ColumnDataSource, LabelSet, LinearAxis, Range1d, Span

from segcore.flux import CubicFlux

from .. import plots
from ..figures import FittedRange, PointLayer, live, make_figure
from ..theme import ACCENT, GREY, INK

__all__ = ["FIG4_GAMMAS", "PAPER_GAMMAS", "FluxFigures"]


def _labels(fig: Any, source: ColumnDataSource, y: str, text: str, key: str) -> Any:
    """Text labels at (φ, ``y``) of ``source``, added to ``fig`` (11 pt).

    Their offsets are the columns ``dx_key``, ``dy_key``, ``al_key`` (set by the scene).
    """
    lab = LabelSet(
        x="phi",
        y=y,
        text=text,
        source=source,
        x_offset=f"dx_{key}",
        y_offset=f"dy_{key}",
        text_align=f"al_{key}",
        text_baseline="bottom",
        text_font_size="11pt",
    )
    fig.add_layout(lab)
    return lab


#: The members of fig. 3a of part 2 and their dash styles (caption order).
PAPER_GAMMAS = ((0.35, "dashed"), (0.9, "solid"))
#: The members of fig. 4 of part 2 besides the quadratic (solid), and their dash styles.
FIG4_GAMMAS = ((0.35, "dashed"), (0.9, "dashdot"))

#: φ axis of the three figures (a little wider than [0, 1] so the end points show).
_PHI_RANGE = (-0.02, 1.02)


#: the current flux's curves (accent, thick)
_CURRENT = {"line_color": ACCENT, "line_width": 3}
#: the chords of figs 3a and 3b (part 2) and 7b (part 4)
_CHORD = "#1f4e9c"
#: the special points φ_inf, φ_C, φ_D, … and the maxima of the speeds
_SPECIAL = {"size": 9, "color": "#c0392b"}


def _phi_figure(title: str, xlabel: str, ylabel: str, y_range: tuple[float, float]) -> Any:
    """A figure over the φ axis :data:`_PHI_RANGE` with fixed ``y_range``."""
    return make_figure(title, xlabel, ylabel, x_range=_PHI_RANGE, y_range=y_range)


class FluxFigures:
    """The three figures of :class:`~.flux.FluxScene`, built once (a mixin).

    ``paper_renderers`` collects what the scene's ``paper`` switch shows or hides.
    """

    def _build_flux(self, quad: dict[str, Any]) -> Any:
        """(a) F(φ) with the quadratic for comparison and the probe chords (part 4 fig. 7b).

        F is normalised to max F = 1/4 (part 2 §3), so fixed axes hold every member; what γ
        moves is drawn live (overlay canvas), the quadratic and the axes are painted once.
        """
        f1 = _phi_figure(
            r"Flux $$F(\phi)$$  (part 2 fig. 3a)",
            r"small-particle concentration $$\phi$$ (dimensionless)",
            r"$$F(\phi)$$ (dimensionless)",
            y_range=(-0.01, 0.27),
        )
        f1.line(
            quad["phi"],
            quad["F"],
            line_color="#999999",
            line_width=1.2,
            legend_label="quadratic (2.14)",
        )
        self._add_fig3a(f1, quad["phi"])
        self.src_F = ColumnDataSource({"phi": [], "F": [], "negF": []})
        r_F = f1.line("phi", "F", source=self.src_F, legend_label="current F(φ)", **_CURRENT)
        self.src_probe_chords = ColumnDataSource(plots.empty_lines())
        r_pc = f1.multi_line(
            "xs", "ys", source=self.src_probe_chords, line_color=_CHORD, line_width=1.6
        )
        self.src_pts = ColumnDataSource(
            {
                "name": [],
                "phi": [],
                "F": [],
                "negF": [],
                **{f"{c}_{k}": [] for c in ("dx", "dy", "al") for k in ("F", "nF")},
            }
        )
        r_pts = f1.scatter(
            "phi", "F", source=self.src_pts, legend_label="special points", **_SPECIAL
        )
        lab1 = _labels(f1, self.src_pts, "F", "name", "F")
        f1.legend.location = "top_right"
        live(r_F, r_pc, r_pts, lab1, *f1.legend)
        return f1

    def _add_fig3a(self, f1: Any, phi: np.ndarray) -> None:
        """The paper's members of fig. 3a (part 2), hidden with ``paper``.

        γ = 0.35 thick dashed (convex), γ = 0.90 thick solid (non-convex) with its inflexion
        φ_inf (3.5) (grey circle); the quadratic is drawn thin solid by :meth:`_build_flux`.
        """
        for gam, dash in PAPER_GAMMAS:
            fx = CubicFlux(gam)
            F = np.asarray(fx.F(phi), dtype=float)
            self.paper_renderers.append(
                f1.line(
                    phi,
                    F,
                    line_color=INK,
                    line_width=2.2,
                    line_dash=dash,
                    legend_label=f"γ = {gam:.2f} (fig. 3a)",
                )
            )
            if fx.phi_inf is not None and fx.phi_inf <= 1.0:
                p = float(fx.phi_inf)
                self.paper_renderers.append(
                    f1.scatter([p], [float(fx.F(p))], size=9, color=GREY, legend_label="φ_inf")
                )

    def _build_neg_flux(self) -> Any:
        """(b) −F(φ) with the semi-shock chords (part 2 fig. 3b) and φ_inf (3.5)."""
        f2 = _phi_figure(
            r"$$-F(\phi)$$: chords and image points  (part 2 fig. 3b)",
            r"$$\phi$$ (dimensionless)",
            r"$$-F(\phi)$$ (dimensionless)",
            y_range=(-0.27, 0.01),
        )
        r_nF = f2.line(
            "phi",
            "negF",
            source=self.src_F,
            line_color="#111111",
            line_width=3,
            legend_label="−F(φ)",
        )
        self.src_chords = ColumnDataSource(plots.empty_lines())
        semi = {"line_width": 2, "line_dash": "dashdot", "legend_label": "chords"}
        r_ch = f2.multi_line("xs", "ys", source=self.src_chords, line_color=_CHORD, **semi)
        r_pts2 = f2.scatter("phi", "negF", source=self.src_pts, **_SPECIAL)
        lab2 = _labels(f2, self.src_pts, "negF", "name", "nF")
        self.span_inf = Span(
            location=0.0,
            dimension="height",
            line_dash="dotted",
            line_color="#777777",
            visible=False,
        )
        f2.add_layout(self.span_inf)
        f2.legend.location = "bottom_right"
        live(r_nF, r_ch, r_pts2, lab2, self.span_inf, *f2.legend)
        return f2

    def _build_velocities(self) -> Any:
        """(c) |w^l|, |w^s| (3.1) against φ, and 1 − φ on the upper axis (part 2 fig. 4)."""
        f3 = _phi_figure(
            r"Segregation velocities $$|w^l|,\ |w^s|$$  (part 2 fig. 4)",
            r"small-particle concentration $$\phi$$ (dimensionless)",
            r"$$|w^l|,\ |w^s|$$ (dimensionless)",
            y_range=(0.0, 1.0),
        )
        self.w_range = FittedRange(f3.y_range, shrink=0.6)
        # the upper axis of fig. 4: the large-particle concentration 1 − φ
        f3.extra_x_ranges = {"large": Range1d(1.0 - _PHI_RANGE[0], 1.0 - _PHI_RANGE[1])}
        f3.add_layout(
            LinearAxis(
                x_range_name="large",
                axis_label=r"large-particle concentration $$1 - \phi$$ (dimensionless)",
            ),
            "above",
        )
        self._add_fig4(f3)
        self.src_w = ColumnDataSource({"phi": [], "one_minus_phi": [], "wl": [], "ws": []})
        r_wl = f3.line(
            "phi",
            "wl",
            source=self.src_w,
            line_alpha=0.55,
            legend_label="current |w^l| (large)",
            **_CURRENT,
        )
        r_ws = f3.line(
            "phi", "ws", source=self.src_w, legend_label="current |w^s| (small)", **_CURRENT
        )
        self.src_wmax = ColumnDataSource(
            {"phi": [], "w": [], "label": [], "dx_w": [], "dy_w": [], "al_w": []}
        )
        r_wm = f3.scatter("phi", "w", source=self.src_wmax, **_SPECIAL)
        lab3 = _labels(f3, self.src_wmax, "w", "label", "w")
        f3.legend.location = "top_center"
        live(r_wl, r_ws, r_wm, lab3, *f3.legend)
        return f3

    def _add_fig4(self, f3: Any) -> None:
        """The paper's velocities of fig. 4 (part 2) and its points A, B, C, hidden with ``paper``.

        Large grey, small black; quadratic solid, γ = 0.35 dashed, γ = 0.9 dash-dot; the
        data come with S_r (:meth:`_update_fig4`).
        """
        self.src_wref: dict[float, ColumnDataSource] = {}
        for gam, dash in ((0.0, "solid"), *FIG4_GAMMAS):
            src = ColumnDataSource({"phi": [], "wl": [], "ws": []})
            name = "quadratic" if gam == 0.0 else f"γ = {gam:g}"
            for col, colour in (("wl", GREY), ("ws", INK)):
                self.paper_renderers.append(
                    f3.line(
                        "phi",
                        col,
                        source=src,
                        line_color=colour,
                        line_width=1.8,
                        line_dash=dash,
                        legend_label=f"{name} (fig. 4)",
                    )
                )
            self.src_wref[gam] = src
        self.pts_w = PointLayer(f3, color=INK, size=8)
        self.paper_renderers += [self.pts_w.renderer, self.pts_w.labels]
        # the velocities scale with S_r: live, as the current ones (the legend is live too)
        live(*[r for r in self.paper_renderers if r in f3.renderers or r is self.pts_w.labels])
