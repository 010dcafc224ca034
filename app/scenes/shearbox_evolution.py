"""Shear-box evolution φ(ẑ, t̂): segregation with diffusive remixing (part 3, fig. 5b/c).

Solves (3.2)–(3.3) from large-below-small (the experiment's initial state) in a box of height
1/tan θ_max (θ_max = 30°), shown as a heat map of φ(ẑ, t̂) like fig. 5(b)/(c) of the letter,
with the steady profile (3.14) and the non-diffuse segregation time t̂_s marked (the
normally graded solution of part 2 with ξ = t̂/H, ψ_A = 1 − Φ: (3.7)–(3.10)).  Runs in the
background with progress and cancel.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource, LinearColorMapper, Span

from segcore.flux import CubicFlux, check_unit
from segcore.inflow.graded import graded
from segcore.numerics.march import check_cells, check_positive
from segcore.numerics.reference import steady_profile_cells
from segcore.numerics.shearbox import box_height, solve_shearbox

from ..figures import make_figure
from ..theme import INK, PHI_PALETTE
from .base import Scene, slider
from .declared import own_parameters
from .solver_common import (
    BackgroundSolve,
    exact_and_numeric,
    image_data,
    image_figure,
    quantity_table,
)
from .stale import StaleMarks

__all__ = ["ShearBoxScene", "segregation_time"]

_EXPLANATION = r"""
### Shear-box evolution

$$\partial_{\hat t}\phi - \partial_{\hat z}(S_r F(\phi)) = \partial_{\hat z}(D_r\partial_{\hat z}\phi)$$
(3.2) with no flux through the base and the surface (3.3). Large grains start at the bottom.
The dashed line is the non-diffuse segregation time t̂_s; the right panel compares the last
profile with the steady balance (3.12)–(3.14), with κ = 0.89 and S_r/D_r = 29.6 as fitted in
the paper.
"""


def segregation_time(kappa: float, Phi: float, Sr: float, H: float) -> float | None:
    """t̂_s of the non-diffuse box: H ξ_F of graded inflow with ψ_A = 1 − Φ ((3.6)–(3.10))."""
    xi_F = graded(1.0 - Phi, Sr, gamma=kappa).values.get("xi_F")
    return None if xi_F is None else H * float(xi_F)


class ShearBoxScene(StaleMarks, BackgroundSolve, own_parameters("shearbox"), Scene):
    """Heat map of φ(ẑ, t̂), steady profile (3.14) and t̂_s."""

    explanation = _EXPLANATION
    presets = {
        "Fig. 5(c): cubic, κ = 0.89, S_r = 0.030, S_r/D_r = 29.6": {
            "kappa": 0.89, "Sr": 0.03, "Pe": 29.6, "Phi": 0.5},
        "Fig. 5(b): quadratic, S_r = 0.016, S_r/D_r = 20.9": {
            "kappa": 0.0, "Sr": 0.016, "Pe": 20.9, "Phi": 0.5},
    }  # fmt: skip

    def _build(self) -> None:
        self._build_runner()
        self.H = box_height(30.0)
        self.mapper = LinearColorMapper(palette=PHI_PALETTE, low=0.0, high=1.0)
        f, self.src_img = image_figure(
            r"$$\phi(\hat z/h, \hat t)$$  (fig. 5b/c)",
            r"$$\hat t$$ (shear cycles)",
            r"$$\hat z/h$$ (height / box height)",
            self.mapper,
        )
        self.span_ts = Span(location=0.0, dimension="height", line_dash="dashed",
                            line_color=INK, line_width=2, visible=False)  # fmt: skip
        f.add_layout(self.span_ts)
        self.fig_map = f
        self.src_prof = ColumnDataSource({"z": [], "phi": [], "steady": []})
        g = make_figure(
            "Last profile against the steady balance (3.14)",
            r"$$\phi$$ (dimensionless)",
            r"$$\hat z/h$$ (height / box height)",
        )
        exact_and_numeric(g, self.src_prof, ("steady", "z"), ("phi", "z"), "steady (3.14)")
        self.fig_prof = g
        self.figures = [self.fig_map, self.fig_prof]
        self.summary = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))

    def job_key(self) -> tuple:
        return self.own_key()

    def job(self):
        if not (np.isfinite(self.Pe) and self.Pe > 0):
            raise ValueError(f"S_r/D_r must be a number > 0, got {self.Pe}")
        flux = CubicFlux(self.kappa)  # validates κ ∈ [0, 1]
        check_unit("Phi", self.Phi)
        check_positive("Sr", self.Sr)
        check_positive("t", self.t_end)
        check_cells(self.n, "cells")
        Sr, Dr, Phi, T, n, H = self.Sr, self.Sr / self.Pe, self.Phi, self.t_end, int(self.n), self.H

        def run(progress):
            r = solve_shearbox(flux, Sr, Dr, Phi, T, n, H=H, snapshots=200, progress=progress)
            return {
                "steps": r.steps, "runtime_s": r.runtime_s, "mass_drift": r.mass_drift,
                "cancelled": r.history["cancelled"], "t": r.history.get("t"),
                "phi": r.history.get("phi"), "z": r.history["z"],
                "steady": steady_profile_cells(flux, Sr, Dr, Phi, H, n),
                "t_s": segregation_time(flux.gamma, Phi, Sr, H),
            }  # fmt: skip

        return run

    def update(self, changed: set[str]) -> None:
        self.start_run()

    def stale_figures(self) -> list[Any]:
        return list(self.figures)

    def show_result(self, r: dict) -> None:
        t, phi = np.asarray(r["t"]), np.asarray(r["phi"])  # (frames, n)
        self.src_img.data = image_data(phi.T, 0.0, float(t[-1]))
        zn = np.asarray(r["z"]) / self.H
        self.src_prof.data = {"z": zn, "phi": phi[-1], "steady": r["steady"]}
        ts = r["t_s"]
        self.span_ts.visible = ts is not None and ts <= t[-1]
        self.span_ts.location = float(ts) if ts is not None else 0.0
        l1 = float(np.sum(np.abs(phi[-1] - r["steady"])) / phi.shape[1])
        rows = [
            ("non-diffuse t̂_s (3.7)–(3.10)", "n/a" if ts is None else f"{ts:.1f} cycles"),
            ("L1 distance of the last profile to (3.14)", f"{l1:.2e}"),
            ("mass drift (relative)", f"{r['mass_drift']:.1e}"),
            ("run time", f"{r['runtime_s']:.2f} s, {r['steps']} steps"),
        ]
        self.summary.object = quantity_table(rows)

    def sidebar(self) -> list[Any]:
        return [self.preset, *(slider(self, k) for k in ("kappa", "Phi", "Sr", "Pe", "t_end")),
                pn.widgets.EditableIntSlider.from_param(self.param.n, start=20, end=400, step=10,
                                                        sizing_mode="stretch_width")]  # fmt: skip

    def main(self) -> Any:
        return self.run_page([self.summary, self.run_controls(self.run_button, self.cancel_button)])
