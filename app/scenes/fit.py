"""Fit your data: which γ, inflow and S_r describe a measured field, and which flux family.

Upload a CSV table ``x,z,phi`` (scaled downstream distance, height, measured concentration)
or load the bundled synthetic example; :func:`segcore.fit.fit` fits the exact homogeneous
(part 2 §5) or normally graded (part 2 §6) inflow solution of Gajjar (2016, thesis) in the
background with progress and cancel.  Shown: the data over the fitted φ(x, z) raster, the
per-station profiles and residuals, the parameters with 95 % profile-likelihood intervals, the AIC
comparison of the flux families and downloads of the fit (JSON, CSV).

Everything derived from an upload (file name, column names, error messages) is escaped
(:func:`escape_text`) before it reaches a Markdown pane; the file is parsed by
:func:`segcore.fit.parse_csv` (``csv`` and a number pattern, nothing executed).
"""

from __future__ import annotations

import hashlib
import json
from importlib import resources
from io import StringIO
from typing import Any

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource, LinearColorMapper

from segcore.fit import MAX_BYTES, FitCancelled, FitData, FitResult, fit, parse_csv
from segcore.flux import FLUXES
from segcore.params import PARAMETERS

from ..figures import PALETTE, legend_above, make_figure
from ..safe import escape_text
from .base import Scene
from .solver_common import BackgroundSolve, button, image_data, image_figure

__all__ = ["FitScene", "EXAMPLE_FILES", "N_BOOT", "RASTER"]

#: Bootstrap refits of a fit in the explorer (fixed: the cost is known before it starts).
N_BOOT = 100
#: (nx, nz) of the fitted raster.
RASTER = (240, 120)
#: problem → bundled synthetic example (segcore/data).
EXAMPLE_FILES = {
    "homogeneous": "fit_example_homogeneous.csv",
    "graded": "fit_example_graded.csv",
}
PROFILES = ("bagnold", "plug", "linear:0.5", "exponential:3.3")
STATION_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
                   "#e377c2", "#17becf")  # fmt: skip

_EXPLANATION = r"""
### Fit your data

Upload a CSV file with a header naming the columns **x, z, phi**: downstream distance and
height in the theory's scaled units (the x, z of the other scenes) and the measured
small-particle concentration in [0, 1], from any number of stations. The exact solution of
the chosen inflow problem is fitted by least squares (a lattice search that is blind to
the jumps the shocks make in the residual), with 95 % profile-likelihood intervals;
*auto* compares every flux family by AIC. Limits: 2 MiB, 20 000 rows.
"""


def example_bytes(problem: str) -> bytes:
    """The bundled synthetic example data set of ``problem``."""
    return resources.files("segcore").joinpath("data", EXAMPLE_FILES[problem]).read_bytes()


class FitScene(BackgroundSolve, Scene):
    """Upload, fit in the background, data over the fitted field, table of intervals."""

    problem = param.Selector(objects=["homogeneous", "graded"], default="homogeneous",
                             label="Inflow problem")  # fmt: skip
    profile = param.Selector(objects=list(PROFILES), default="bagnold", label="Velocity profile")
    family = param.Selector(objects=["auto", *FLUXES], default="cubic", label="Flux family")

    explanation = _EXPLANATION

    def _build(self) -> None:
        self._build_runner()
        self.data: FitData | None = None
        self.data_key = ""
        self.upload = pn.widgets.FileInput(accept=".csv,text/csv", sizing_mode="stretch_width")
        self.upload.param.watch(self._on_upload, "value")
        self.example_button = button("Load the synthetic example", self.load_example,
                                     sizing_mode="stretch_width")  # fmt: skip
        self.fit_button = button("Fit", self.start_run, "primary")
        self.data_info = pn.pane.Markdown("No data loaded.", sizing_mode="stretch_width")
        self.table = pn.pane.Markdown("", sizing_mode="stretch_width", css_classes=["fit-table"])
        self.compare = pn.pane.Markdown("", sizing_mode="stretch_width")
        self.download_json = pn.widgets.FileDownload(
            callback=self._json_file, filename="fit.json", label="Fit (JSON)", embed=False,
            disabled=True, width=150)  # fmt: skip
        self.download_csv = pn.widgets.FileDownload(
            callback=self._csv_file, filename="fit.csv", label="Data and fit (CSV)",
            embed=False, disabled=True, width=170)  # fmt: skip
        self._build_figures()

    def _build_figures(self) -> None:
        self.mapper = LinearColorMapper(palette=PALETTE, low=0.0, high=1.0)  # the one φ map
        f, self.src_img = image_figure(
            r"Data over the fitted $$\phi(x, z)$$",
            r"$$x$$ (downstream, dimensionless)",
            r"$$z$$ (height, dimensionless)",
            self.mapper,
        )
        self.src_pts = ColumnDataSource({"x": [], "z": [], "phi": []})
        f.scatter("x", "z", source=self.src_pts, size=8, line_color="#ffffff", line_width=1.2,
                  fill_color={"field": "phi", "transform": self.mapper})  # fmt: skip
        self.fig_field = f
        self.src_prof = ColumnDataSource({"xs": [], "ys": [], "colour": [], "label": []})
        self.src_obs = ColumnDataSource({"phi": [], "z": [], "res": [], "colour": []})
        g = make_figure(
            "Profiles: data (dots), fit (lines)", r"$$\phi$$", r"$$z$$ (height, dimensionless)"
        )
        g.multi_line("xs", "ys", source=self.src_prof, line_color="colour", line_width=2)
        g.scatter("phi", "z", source=self.src_obs, color="colour", size=6, legend_label="data")
        legend_above(g)
        self.fig_prof = g
        h = make_figure(
            "Residuals (data − fit)",
            r"residual $$\phi - \phi_{fit}$$",
            r"$$z$$ (height, dimensionless)",
        )
        h.scatter("res", "z", source=self.src_obs, color="colour", size=6)
        self.fig_res = h
        self.figures = [self.fig_field, self.fig_prof, self.fig_res]

    # -- data --------------------------------------------------------------------------
    def set_data(self, raw: bytes, name: str) -> bool:
        """Parse uploaded bytes; on error show an escaped message and keep the old data."""
        if len(raw) > MAX_BYTES:
            self.show_error(f"data file larger than the limit of {MAX_BYTES} bytes")
            return False
        try:
            data = parse_csv(raw, name)
        except ValueError as exc:
            self.show_error(str(exc))
            return False
        self.data = data
        self.data_key = hashlib.sha256(raw).hexdigest()
        self.alert.visible = False
        self.data_info.object = (
            f"**{escape_text(name, 80)}**: {data.n} rows at {data.stations.size} stations, "
            f"x from {data.x.min():.3g} to {data.x.max():.3g}."
        )
        return True

    def _on_upload(self, event: Any) -> None:
        if event.new:
            self.set_data(bytes(event.new), self.upload.filename or "upload.csv")

    def load_example(self) -> None:
        """Load the bundled synthetic example of the current problem and fit it."""
        if self.set_data(example_bytes(self.problem), f"{EXAMPLE_FILES[self.problem]} (synthetic)"):
            self.start_run()

    # -- BackgroundSolve hooks ---------------------------------------------------------
    def job_key(self) -> tuple:
        return (self.data_key, self.problem, self.profile, self.family, N_BOOT)

    def job(self) -> Any:
        if self.data is None:
            raise ValueError("no data: upload a CSV file (x, z, phi) or load the example")
        data, problem, profile, family = self.data, self.problem, self.profile, self.family

        def run(progress: Any) -> dict[str, Any]:
            try:
                res = fit(problem, data, profile, family, n_boot=N_BOOT, progress=progress)
            except FitCancelled:
                return {"cancelled": True}
            return {"fit": res, "data": data, "steps": res.n_solves, "runtime_s": res.runtime_s}

        return run

    def update(self, changed: set[str]) -> None:
        """Parameters changed: nothing runs until *Fit* is pressed (uploads can be large)."""

    def show_result(self, r: dict) -> None:
        res: FitResult = r["fit"]
        data: FitData = r["data"]
        self._show_field(res, data)
        self._show_profiles(res, data)
        self.table.object = parameter_table(res)
        self.compare.object = family_table(res)
        self.download_json.disabled = False
        self.download_csv.disabled = False

    # -- figures -----------------------------------------------------------------------
    def _show_field(self, res: FitResult, data: FitData) -> None:
        x, z, phi = fitted_raster(res, float(data.x.max()))
        self.src_img.data = image_data(phi, 0.0, float(x[-1]))
        self.src_pts.data = {"x": data.x, "z": data.z, "phi": data.phi}

    def _show_profiles(self, res: FitResult, data: FitData) -> None:
        zf = np.linspace(0.0, 1.0, 201)
        xs, ys, cols, labels = [], [], [], []
        colour = np.empty(data.n, dtype=object)
        for i, xs_i in enumerate(data.stations):
            c = STATION_COLOURS[i % len(STATION_COLOURS)]
            xs.append(res.predict(np.full_like(zf, xs_i), zf))
            ys.append(zf)
            cols.append(c)
            labels.append(f"x = {xs_i:.3g}")
            colour[data.x == xs_i] = c
        self.src_prof.data = {"xs": xs, "ys": ys, "colour": cols, "label": labels}
        resid = data.phi - res.predict(data.x, data.z)
        self.src_obs.data = {"phi": data.phi, "z": data.z, "res": resid, "colour": list(colour)}

    # -- downloads ---------------------------------------------------------------------
    def _json_file(self) -> StringIO:
        res = None if self.result is None else self.result.get("fit")
        return StringIO("{}" if res is None else json.dumps(res.to_dict(), allow_nan=False))

    def _csv_file(self) -> StringIO:
        if self.result is None or "fit" not in self.result:
            return StringIO("")
        return StringIO(fit_csv(self.result["fit"], self.result["data"]))

    # -- layout ------------------------------------------------------------------------
    def sidebar(self) -> list[Any]:
        sel = pn.widgets.Select.from_param
        return [
            pn.pane.Markdown("**Data (CSV: x, z, phi)**", margin=(0, 10)),
            self.upload, self.example_button, self.data_info,
            sel(self.param.problem, sizing_mode="stretch_width"),
            sel(self.param.profile, sizing_mode="stretch_width"),
            sel(self.param.family, sizing_mode="stretch_width"),
        ]  # fmt: skip

    def main(self) -> Any:
        controls = self.run_controls(self.fit_button, self.cancel_button)
        results = pn.Column(self.table, self.compare,
                            pn.Row(self.download_json, self.download_csv),
                            sizing_mode="stretch_width")  # fmt: skip
        return self.run_page([controls, results])


def fitted_raster(res: FitResult, x_max: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The fitted φ on a regular (x, z) raster over [0, 1.05 x_max] × [0, 1]: (x, z, φ[nz, nx])."""
    nx, nz = RASTER
    x = np.linspace(0.0, 1.05 * x_max, nx)
    z = np.linspace(0.0, 1.0, nz)
    return x, z, res.predict(x[None, :], z[:, None])


def _symbol(name: str) -> str:
    return PARAMETERS[name].symbol if name in PARAMETERS else name


def parameter_table(res: FitResult) -> str:
    """Markdown table of the fitted parameters with their 95 % intervals (numbers only)."""
    rows = ["| parameter | value | 95 % interval |", "|---|---|---|"]
    for k, v in res.params.items():
        ci = res.ci95.get(k)
        iv = "—" if ci is None else f"[{ci[0]:.4g}, {ci[1]:.4g}]"
        rows.append(f"| {_symbol(k)} | {v:.4g} | {iv} |")
    rows.append(f"| residual rms | {res.residual_rms:.3g} | |")
    head = (f"**{res.family} flux, {res.problem} inflow, {res.n_data} measurements, "
            f"{res.n_boot} bootstrap refits, {res.runtime_s:.1f} s**")  # fmt: skip
    return head + "\n\n" + "\n".join(rows)


def family_table(res: FitResult) -> str:
    """Markdown table of the family comparison (AIC), or the single family's AIC."""
    if not res.candidates:
        return f"AIC = {res.aic:.2f} (choose *auto* to compare the flux families)."
    best = min(c["aic"] for c in res.candidates)
    rows = ["| family | parameters | AIC | ΔAIC |", "|---|---|---|---|"]
    for c in sorted(res.candidates, key=lambda c: c["aic"]):
        ps = ", ".join(f"{_symbol(k)} = {v:.4g}" for k, v in c["params"].items())
        rows.append(f"| {c['family']} | {ps} | {c['aic']:.2f} | {c['aic'] - best:.2f} |")
    return "\n".join(rows)


def fit_csv(res: FitResult, data: FitData) -> str:
    """CSV of the data with the fitted φ and the residual."""
    fitted = res.predict(data.x, data.z)
    lines = ["x,z,phi,phi_fit,residual"] + [
        f"{a:.10g},{b:.10g},{c:.10g},{d:.10g},{c - d:.10g}"
        for a, b, c, d in zip(data.x, data.z, data.phi, fitted, strict=True)
    ]
    return "\n".join(lines) + "\n"
