"""Solver lab: the finite-volume ξ-march against the exact inflow solutions (part 2 §5–6).

Pick a problem (homogeneous or normally graded inflow), γ, φ₀ or ψ_A, S_r, ξ, a scheme and
a resolution; see the numerical profile over the exact one, the pointwise error, the L1
error, the run time and conservation, and the work-precision diagram of the benchmark
(``benchmarks/work_precision.py``, segcore against PyClaw).  Runs go to a background thread
with a progress bar and a cancel button; a new slider value cancels the stale run.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource

from segcore.flux import check_unit
from segcore.numerics.march import check_cells, check_positive
from segcore.numerics.problems import resolve_flux, run_problem
from segcore.numerics.schemes import parse_scheme

from ..figures import make_figure
from ..theme import fmt
from .base import Scene, slider
from .declared import own_parameters
from .solver_common import BackgroundSolve, exact_and_numeric, quantity_table
from .stale import StaleMarks

__all__ = ["SolverLabScene"]

STATIC = Path(__file__).resolve().parents[2] / "static"

_EXPLANATION = r"""
### Solver lab: finite volumes against the exact solutions

The steady inflow problems obey $$\phi_\xi + (-S_r F(\phi))_\psi = 0$$ (4.3), marched in ξ
from the inflow with no flux through ψ = 0, 1 (2.21). The scheme uses the exact Godunov flux
(Osher's form: the minimum of −S_rF over [φ_l, φ_r], or the maximum), MUSCL slopes with a
TVD limiter and SSP Runge–Kutta steps, or the one-step MUSCL–Hancock scheme. For these
discontinuous solutions the L1 error falls like Δψ.
"""


class SolverLabScene(StaleMarks, BackgroundSolve, own_parameters("solver-lab"), Scene):
    """Numerical profile, exact profile, error, cost and the work-precision diagram."""

    explanation = _EXPLANATION
    presets = {
        "The PyClaw failure case of the issue (γ = 0.9, φ₀ = 0.8, S_r = 0.5, ξ = 4)": {
            "problem": "homogeneous", "gamma": 0.9, "value": 0.8, "Sr": 0.5, "xi": 4.0},
        "Fig. 7(b) of part 2: semi-shock and fan (γ = 0.9, φ₀ = 0.4)": {
            "problem": "homogeneous", "gamma": 0.9, "value": 0.4, "Sr": 1.0, "xi": 1.5},
        "Fig. 10(c) of part 2: graded, non-convex semi-shock (γ = 0.9, ψ_A = 0.5)": {
            "problem": "graded", "gamma": 0.9, "value": 0.5, "Sr": 1.0, "xi": 2.0},
    }  # fmt: skip

    def _build(self) -> None:
        self._build_runner()
        self.src = ColumnDataSource({"psi": [], "phi": [], "exact": [], "err": []})
        f = make_figure(
            "φ(ψ) at the chosen ξ", r"$$\psi$$ (dimensionless)", r"$$\phi$$ (dimensionless)"
        )
        exact_and_numeric(f, self.src, ("psi", "exact"), ("psi", "phi"), "exact (part 2 §5–6)")
        f.legend.location = "top_right"
        self.fig_profile = f
        g = make_figure(
            r"Cell error $$\phi - \phi_{exact}$$",
            r"$$\psi$$ (dimensionless)",
            "error (dimensionless)",
        )
        g.line("psi", "err", source=self.src, line_width=1.5, color="#1f4e9c")
        self.fig_err = g
        self.figures = [self.fig_profile, self.fig_err]
        self.summary = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))
        png = STATIC / "work_precision_inflow.png"
        self.wp_image = (
            pn.pane.PNG(str(png), sizing_mode="stretch_width")
            if png.exists()
            else pn.pane.Markdown("Run `python benchmarks/work_precision.py` for the diagram.")
        )

    # -- the job -----------------------------------------------------------------------
    def job_key(self) -> tuple:
        return self.own_key()

    def job(self):
        key = "phi0" if self.problem == "homogeneous" else "psiA"
        kw: dict[str, Any] = dict(n=int(self.n), scheme=self.scheme, gamma=self.gamma,
                                  Sr=self.Sr, xi=self.xi, **{key: self.value})  # fmt: skip
        problem = self.problem
        # validate here, in the session's thread, so the alert is shown at once
        resolve_flux(self.gamma)
        check_unit(key, self.value)
        check_positive("Sr", self.Sr)
        check_positive("xi", self.xi, allow_zero=True)
        check_cells(self.n, "cells N")
        parse_scheme(self.scheme)
        return lambda progress: run_problem(problem, progress=progress, **kw)

    def update(self, changed: set[str]) -> None:
        self.start_run()

    def stale_figures(self) -> list[Any]:
        return list(self.figures)

    def show_result(self, r: dict) -> None:
        p = r["profile"]
        phi, ex = np.asarray(p["phi"]), np.asarray(p["phi_exact"])
        self.src.data = {"psi": p["psi"], "phi": phi, "exact": ex, "err": phi - ex}
        self.fig_profile.title.text = (
            f"φ(ψ) at ξ = {p['xi']:g}: {r['structure']}, {r['scheme']}, N = {phi.size}"
        )
        rows = [
            ("structure", r["structure"]),
            ("L1 error", f"{r['l1_error']:.3e}"),
            ("run time (solve)", f"{r['runtime_s'] * 1e3:.1f} ms, {r['steps']} steps"),
            ("exact solution time", f"{r['exact_time_s'] * 1e3:.1f} ms"),
            ("mass drift (relative)", f"{r['mass_drift']:.1e}"),
            ("min φ, max φ", f"{fmt(r['min_phi'], 3)}, {fmt(r['max_phi'], 6)}"),
        ]
        self.summary.object = quantity_table(rows)

    # -- layout ------------------------------------------------------------------------
    def sidebar(self) -> list[Any]:
        return [
            self.preset,
            pn.widgets.Select.from_param(self.param.problem, sizing_mode="stretch_width"),
            slider(self, "gamma"),
            slider(self, "value"),
            slider(self, "Sr"),
            slider(self, "xi"),
            pn.widgets.Select.from_param(self.param.scheme, sizing_mode="stretch_width"),
            pn.widgets.EditableIntSlider.from_param(
                self.param.n, start=25, end=6400, step=25, sizing_mode="stretch_width"
            ),  # fmt: skip
        ]

    def main(self) -> Any:
        controls = self.run_controls(self.run_button, self.cancel_button)
        card = pn.Card(self.wp_image, title="Work-precision (benchmark)", collapsed=False,
                       sizing_mode="stretch_width")  # fmt: skip
        return self.run_page([self.summary, controls], card)
