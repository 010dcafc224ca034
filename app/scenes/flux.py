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

from segcore.flux import CubicFlux, QuadraticFlux

from .. import plots
from ..figures import PinLayer, axis_limits, csv_download, figure_grid, set_data
from ..params import scene_problem, widget_param
from ..theme import fmt
from .base import Scene, pin_buttons, selector, slider
from .cache import flux_of
from .flux_figures import FIG4_GAMMAS, FluxFigures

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


#: label font size of the special points' labels (px; 11 pt, :mod:`.flux_figures`)
_FONT_PX = 11.0 * 4.0 / 3.0


def _placed(fig: Any, x: Any, y: Any, text: Any, key: str) -> dict[str, list[Any]]:
    """Offsets for labels at (x, y) on ``fig`` that neither overlap nor leave the frame."""
    lims = axis_limits(fig, {"x": x, "y": y})
    d = plots.place_labels(list(x), list(y), [str(t) for t in text], *lims, font_px=_FONT_PX)
    return {f"dx_{key}": d["dx"], f"dy_{key}": d["dy"], f"al_{key}": d["align"]}


def _fig7_probe() -> float:
    return round(CubicFlux(0.9).phi_max, 4)


class FluxScene(FluxFigures, Scene):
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
