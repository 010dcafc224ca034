"""Flux scene: F and −F, the segregation velocities, special points and chords.

Gajjar & Gray (2014), J. Fluid Mech. 757 (part 2 of the reference), figs 3 and 4 and
§3: the cubic flux (3.4), φ_inf (3.5), the image point (3.6)/(3.7), φ_C (3.8), φ_D (3.9) and
the segregation velocities (3.1); Gajjar et al. (2016), J. Fluid Mech. 794 (part 4), fig. 7:
the chords from (φ, F(φ)) to (0, 0) and (1, 0) whose slopes are the particle velocities.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource, LabelSet, LinearAxis, Range1d, Span

from segcore.flux import CubicFlux, QuadraticFlux

from .. import plots
from ..figures import (
    FittedRange,
    PinLayer,
    PointLayer,
    axis_limits,
    csv_download,
    figure_grid,
    live,
    make_figure,
    set_data,
)
from ..params import scene_problem, widget_param
from ..theme import ACCENT, GREY, INK, fmt
from .base import Scene, pin_buttons, selector, slider
from .cache import flux_of

__all__ = ["FluxScene"]

_EXPLANATION = r"""
### Segregation flux functions

In the streamfunction coordinates (ξ, ψ) the small-particle concentration φ obeys
$$\partial_\xi\phi + \partial_\psi\big(-S_r F(\phi)\big) = 0$$ (part 2, (4.4)). The cubic family

$$F(\phi) = A_\gamma\,\phi(1-\phi)(1-\gamma\phi),\qquad 0\le\gamma\le 1 \qquad (3.4)$$

is skewed towards φ = 0 and normalised to max F = 1/4. −F is convex for γ ≤ ½; otherwise F
has an inflexion at $$\phi_{inf} = (1+\gamma)/3\gamma$$ (3.5). The segregation velocities are the
chord slopes $$w^l = S_r F/(1-\phi)$$ and $$w^s = -S_r F/\phi$$ (3.1). For a non-convex F the
image point φ° of φ satisfies

$$F'(\phi^\circ) = \frac{F(\phi)-F(\phi^\circ)}{\phi-\phi^\circ} \qquad (3.6)$$

and a semi-shock joins φ to φ°. Two pairs matter: {1, φ_C} with $$\phi_C = 1/2\gamma$$ (3.8) and
{φ_D, 1} with $$\phi_D = (1-\gamma)/\gamma$$ (3.9).
"""


def _labels(fig: Any, source: ColumnDataSource, y: str, text: str, key: str) -> Any:
    """Text labels at (φ, ``y``) of ``source``, added to ``fig`` (11 pt).

    Their offsets are the columns ``dx_key``, ``dy_key``, ``al_key`` (:func:`_placed`).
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


#: label font size of :func:`_labels` (px; 11 pt)
_FONT_PX = 11.0 * 4.0 / 3.0


def _placed(fig: Any, x: Any, y: Any, text: Any, key: str) -> dict[str, list[Any]]:
    """Offsets for labels at (x, y) on ``fig`` that neither overlap nor leave the frame."""
    lims = axis_limits(fig, {"x": x, "y": y})
    d = plots.place_labels(list(x), list(y), [str(t) for t in text], *lims, font_px=_FONT_PX)
    return {f"dx_{key}": d["dx"], f"dy_{key}": d["dy"], f"al_{key}": d["align"]}


#: The members of fig. 3a of part 2 and their dash styles (caption order).
PAPER_GAMMAS = ((0.35, "dashed"), (0.9, "solid"))
#: The members of fig. 4 of part 2 besides the quadratic (solid), and their dash styles.
FIG4_GAMMAS = ((0.35, "dashed"), (0.9, "dashdot"))

#: φ axis of the three figures (a little wider than [0, 1] so the end points show).
_PHI_RANGE = (-0.02, 1.02)


#: the current flux's curves (accent, thick)
_CURRENT = {"line_color": ACCENT, "line_width": 3}
#: the special points φ_inf, φ_C, φ_D, … and the maxima of the speeds
_SPECIAL = {"size": 9, "color": "#c0392b"}


def _phi_figure(title: str, xlabel: str, ylabel: str, y_range: tuple[float, float]) -> Any:
    """A figure over the φ axis :data:`_PHI_RANGE` with fixed ``y_range``."""
    return make_figure(title, xlabel, ylabel, x_range=_PHI_RANGE, y_range=y_range)


def _fig7_probe() -> float:
    return round(CubicFlux(0.9).phi_max, 4)


class FluxScene(Scene):
    """Figs 3 and 4 of part 2 and fig. 7 of part 4, live."""

    probe = widget_param(scene_problem("flux")["probe"])

    paper = widget_param(scene_problem("flux")["paper"])

    watch = ("gamma", "family", "Sr")
    local_watch = ("probe", "paper")
    url_parameters = ("probe", "paper")
    own_params = scene_problem("flux")
    explanation = _EXPLANATION
    presets = {
        "Part 2, fig. 3a: γ = 0.35 (convex) and the quadratic": {
            "family": "cubic",
            "gamma": 0.35,
            "probe": 0.5,
            "paper": True,
        },
        "Part 2, fig. 3a/b: γ = 0.9 (non-convex), chords 1–φ_C, φ_D–1": {
            "family": "cubic",
            "gamma": 0.9,
            "probe": 0.85,
        },
        "Part 2, fig. 4: velocities, γ = 0.35": {
            "family": "cubic",
            "gamma": 0.35,
            "Sr": 1.0,
            "probe": 0.5,
            "paper": True,
        },
        "Part 2, fig. 4: velocities, γ = 0.9": {
            "family": "cubic",
            "gamma": 0.9,
            "Sr": 1.0,
            "probe": 0.5,
            "paper": True,
        },
        "Part 4, fig. 7b: chords at φ = φ_R, γ = 0.9": {
            "family": "cubic",
            "gamma": 0.9,
            "Sr": 1.0,
            "probe": _fig7_probe(),
        },
    }

    # -- construction ------------------------------------------------------------------
    def _build(self) -> None:
        #: the curves and points of the paper's figures (shown with ``paper``)
        self.paper_renderers: list[Any] = []
        f1 = self._build_flux(plots.flux_curves(QuadraticFlux()))
        f2 = self._build_neg_flux()
        f3 = self._build_velocities()
        # pinned states (thin grey dashed): F, −F and both speeds of each pinned flux
        self.pins = {"F": PinLayer(f1), "negF": PinLayer(f2), "w": PinLayer(f3)}
        self.fig_F, self.fig_negF, self.fig_w = f1, f2, f3
        self.figures = [f1, f2, f3]
        self.summary = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))
        self.downloads = pn.Row(
            csv_download(self._csv_curves, "flux_curves.csv", "F, −F, w (CSV)"),
            csv_download(self._csv_points, "flux_points.csv", "special points (CSV)"),
        )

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
            "xs", "ys", source=self.src_probe_chords, line_color="#1f4e9c", line_width=1.6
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
        r_ch = f2.multi_line(
            "xs",
            "ys",
            source=self.src_chords,
            line_color="#1f4e9c",
            line_width=2,
            line_dash="dashdot",
            legend_label="chords",
        )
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

    # -- updates -----------------------------------------------------------------------
    def update(self, changed: set[str]) -> None:
        flux = flux_of(self.controls)
        Sr = float(self.controls.Sr)
        if not (np.isfinite(Sr) and Sr > 0):
            raise ValueError(f"Sr must be > 0, got {self.controls.Sr!r}")
        probe = float(self.probe)
        if not (0.0 <= probe <= 1.0):
            raise ValueError(f"probe concentration phi must lie in [0, 1], got {probe!r}")
        if changed & {"gamma", "family"}:
            set_data(self.src_F, plots.flux_curves(flux))
            pts = plots.flux_special_points(flux)
            pts.update(_placed(self.fig_F, pts["phi"], pts["F"], pts["name"], "F"))
            pts.update(_placed(self.fig_negF, pts["phi"], pts["negF"], pts["name"], "nF"))
            set_data(self.src_pts, pts)
            pinf = flux.phi_inf
            self.span_inf.visible = pinf is not None and pinf < 1.0
            self.span_inf.location = float(pinf) if pinf is not None else 0.0
        if changed & {"paper"}:
            for r in self.paper_renderers:
                r.visible = bool(self.paper)
        if changed & {"Sr"} or not len(self.src_wref[0.0].data["phi"]):
            self._update_fig4(Sr)
        if changed & {"gamma", "family", "Sr"}:
            w = plots.velocity_curves(flux, Sr)
            set_data(self.src_w, w)
            # the axis follows max |w| (S_r F′(0)) with hysteresis: steady while γ is dragged
            self.w_range.fit(0.0, float(max(np.max(w["wl"]), np.max(w["ws"])) * 1.12))
            i = int(np.argmax(w["wl"]))
            wmax = {
                "phi": [float(w["phi"][i]), 0.0],
                "w": [float(w["wl"][i]), float(w["ws"][0])],
                "label": ["max |w^l| (φ_C)" if not flux.convex else "max |w^l|", "max |w^s|"],
            }
            set_data(self.src_wmax, {**wmax, **self._place_fig4(wmax)})
        probe_chords = plots.flux_chords(flux, probe)
        n_fixed = 0 if flux.convex else 2
        set_data(
            self.src_probe_chords,
            {
                "xs": probe_chords["xs"][n_fixed : n_fixed + 2],
                "ys": [-y for y in probe_chords["ys"][n_fixed : n_fixed + 2]],
                "name": probe_chords["name"][n_fixed : n_fixed + 2],
            },
        )
        set_data(
            self.src_chords, {k: v[:n_fixed] + v[n_fixed + 2 :] for k, v in probe_chords.items()}
        )
        self.set_text(self.summary, self._summary_md(flux, Sr, probe))

    def _place_fig4(self, wmax: dict[str, Any]) -> dict[str, list[Any]]:
        """Offsets of the current maxima's labels, placed together with A, B, C (fig. 4)."""
        d = self.pts_w.source.data
        n = len(d["x"]) if self.paper else 0
        x = [*list(d["x"])[:n], *wmax["phi"]]
        y = [*list(d["y"])[:n], *wmax["w"]]
        text = [*list(d["label"])[:n], *wmax["label"]]
        cols = _placed(self.fig_w, x, y, text, "w")
        if n:  # A, B, C keep the places found together with the maxima
            set_data(
                self.pts_w.source,
                {
                    **dict(d),
                    "dx": cols["dx_w"][:n],
                    "dy": cols["dy_w"][:n],
                    "align": cols["al_w"][:n],
                },
            )
        return {k: v[n:] for k, v in cols.items()}

    def _update_fig4(self, Sr: float) -> None:
        """The velocities of fig. 4 at this S_r, and its points A, B, C (part 2 §3)."""
        for gam, src in self.src_wref.items():
            fx = QuadraticFlux() if gam == 0.0 else CubicFlux(gam)
            w = plots.velocity_curves(fx, Sr)
            set_data(src, {k: w[k] for k in ("phi", "wl", "ws")})
        convex, nonconvex = CubicFlux(FIG4_GAMMAS[0][0]), CubicFlux(FIG4_GAMMAS[1][0])
        pc = float(nonconvex.phi_crit)
        # A: a small grain among large ones, |w^s|(0) = S_r F′(0); B: a large grain among
        # small ones, |w^l|(1) = −S_r F′(1) (γ = 0.35); C: the fastest large grains at φ_C
        # (γ = 0.9), faster than an isolated one
        self.pts_w.update(
            {
                "x": [0.0, 1.0, pc],
                "y": [
                    Sr * float(convex.dF(0.0)),
                    -Sr * float(convex.dF(1.0)),
                    float(nonconvex.w_large(pc, Sr)),
                ],
                "label": ["A", "B", "C"],
            }
        )

    def _summary_md(self, flux: Any, Sr: float, probe: float) -> str:
        def fmt(v: float | None) -> str:
            return "—" if v is None else f"{v:.4f}"

        s = flux.summary()
        rows = [
            (
                "family",
                f"`{s['family']}`"
                + (f", γ = {flux.params['gamma']:.3f}" if "gamma" in flux.params else ""),
            ),
            ("A (normalisation)", fmt(s.get("A"))),
            ("φ_max (max of F)", fmt(s["phi_max"])),
            ("φ_inf (3.5)", fmt(s["phi_inf"])),
            ("φ_C = 1° (3.8)", fmt(s["phi_crit"])),
            ("φ_D (3.9)", fmt(s["phi_D"])),
            ("−F convex", "yes" if s["convex"] else "no"),
            ("max small-particle speed S_r F′(0)", fmt(float(Sr * flux.dF(0.0)))),
        ]
        if not flux.convex and flux.phi_inf is not None and probe >= flux.phi_inf:
            rows.append(
                (f"image point of φ = {probe:.3f}", fmt(float(flux.image(np.asarray(probe)))))
            )
        return "| quantity | value |\n|---|---|\n" + "\n".join(f"| {a} | {b} |" for a, b in rows)

    # -- pins ----------------------------------------------------------------------------
    def pin_label(self) -> str:
        """The current flux as a pin's label."""
        c = self.controls
        g = f", γ = {fmt(c.gamma, 3)}" if "gamma" in flux_of(c).params else ""
        return f"{c.family}{g}, S_r = {fmt(c.Sr, 3)}"

    def pin(self) -> None:
        """Keep the current F, −F, |w^l| and |w^s| (drawn thin grey dashed), labelled."""
        label = self.pin_label()
        d, w = self.src_F.data, self.src_w.data
        self.pins["F"].add(label, [d["phi"]], [d["F"]], ["F"])
        self.pins["negF"].add(label, [d["phi"]], [d["negF"]], ["−F"])
        self.pins["w"].add(label, [w["phi"], w["phi"]], [w["wl"], w["ws"]], ["|w^l|", "|w^s|"])

    def clear_pins(self) -> None:
        for layer in self.pins.values():
            layer.clear()

    # -- CSV ---------------------------------------------------------------------------
    def _csv_curves(self) -> str:
        d = dict(self.src_F.data)
        w = self.src_w.data
        d.update({"wl_abs": w.get("wl", []), "ws_abs": w.get("ws", [])})
        return plots.columns_to_csv(
            d, header=f"flux {flux_of(self.controls)!r}, Sr = {self.controls.Sr}"
        )

    def _csv_points(self) -> str:
        return plots.columns_to_csv(
            dict(self.src_pts.data), header=f"special points of {flux_of(self.controls)!r}"
        )

    # -- layout ------------------------------------------------------------------------
    def sidebar(self) -> list[Any]:
        c = self.controls
        return [
            self.preset,
            selector(c, "family"),
            slider(c, "gamma"),
            slider(c, "Sr"),
            slider(self, "probe"),
            pin_buttons(self),
        ]

    def main(self) -> Any:
        return pn.Column(
            self.alert,
            pn.Row(
                pn.Column(
                    pn.pane.Markdown(self.explanation, sizing_mode="stretch_width"),
                    sizing_mode="stretch_width",
                ),
                pn.Column(self.summary, self.downloads, sizing_mode="stretch_width"),
                sizing_mode="stretch_width",
            ),
            figure_grid(self.figures),
            sizing_mode="stretch_width",
        )
