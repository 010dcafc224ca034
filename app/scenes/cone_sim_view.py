"""Simulation and plan-view panels of the cone scene (part 5, §5.4 of Gajjar's thesis).

:class:`ConeSimViews` is mixed into :class:`app.scenes.cone.ConeScene`: it builds the animated
h(r, t) plot, the front position against time (fig. 5.3b) with the 0.148 m/s chute speed, the
overhead plan view (the thickness field, the gate, the rim and the critical radii) and runs
the simulation in the background through :class:`~app.scenes.solver_common.BackgroundRuns`
(progress bar, cancel button; a newer submission supersedes a stale run), the same runner
as the solver scenes'.  UI work from the worker thread is scheduled on the session's
document with ``add_next_tick_callback``.
"""

from __future__ import annotations

from dataclasses import replace
from functools import partial
from typing import Any

import numpy as np
from bokeh.models import ColumnDataSource, LinearColorMapper, Span

from segcore.cone.data import load_parameters
from segcore.cone.material import Material, table_a_material
from segcore.cone.simulation import ConeSimConfig, ConeSimResult
from segcore.cone.steady import SteadyCone

from ..figures import FittedRange, fit_extent, live, make_figure, set_data
from ..theme import PHI_PALETTE
from . import cone_plots as cp
from .cone_runner import ConeJob
from .solver_common import BackgroundRuns, FramePlayer, add_glyphs, button, image_figure

__all__ = ["ConeSimViews"]

_A = table_a_material()
_CHUTE_SPEED_MM_S = 148.0  # fig. 5.3: planar-chute front speed, §5.1.2
#: Basal (plan-view) radius of the cone, §5.1.1: the scene reads all radii as plan radii, as
#: the printed (5.58) implies and as Table B's overhead photographs measure.
PLAN_RIM_MM = float(load_parameters()["R_base"].value)
#: Fluxes (cm³/s) of the sweep button, spanning Table B.
SWEEP_Q = (8.0, 12.0, 16.0, 20.0, 24.0, 28.0, 32.0, 36.0)


def _key(cfg: ConeSimConfig) -> tuple[Any, ...]:
    """Cache key of a run (the config is frozen; floats rounded against slider noise)."""
    return (round(cfg.Q, 12), cfg.t_end, cfg.n, round(cfg.r0, 9), cfg.material, cfg.dt_out)


class ConeSimViews(FramePlayer, BackgroundRuns):
    """Simulation figures, plan view and background-run handling of the cone scene."""

    # attributes provided by the scene
    Q: float
    r0_mm: float
    cancelled_text = "Simulation cancelled."

    def fit_q_ranges(self) -> None:
        """Refit the axes of the r_crit and fingers figures (the scene's)."""

    def _build_sim(self) -> None:
        self.src_frame = ColumnDataSource({"r": [], "h": [], "u": []})
        f = make_figure("Simulation h(r, t)  (§5.4, axisymmetric)", r"$$r$$ (mm)", r"$$h$$ (mm)",
                        x_range=(0.0, 1.0), y_range=(0.0, 1.0))  # fmt: skip
        # its own copy of the steady h(r): drawn only while this figure is in view.  It moves
        # with Q, so it is live over axes the server fits (a step repaints the overlay only);
        # the legend shows static twins
        self.src_steady_sim = ColumnDataSource({"r": [], "h": []})
        steady = dict(line_color="#999999", line_width=1.5)
        sim = dict(line_color="#d35400", line_width=3)
        live(f.line("r", "h", source=self.src_steady_sim, **steady),
             f.line("r", "h", source=self.src_frame, **sim))  # fmt: skip
        f.line([np.nan], [np.nan], legend_label="steady (5.59a)", **steady)
        f.line([np.nan], [np.nan], legend_label="simulation", **sim)
        self.sim_ranges = (FittedRange(f.x_range, pad=0.02), FittedRange(f.y_range, pad=0.02))
        f.add_layout(
            Span(
                location=_A.h_start * 1e3,
                dimension="width",
                line_dash="dotted",
                line_color="#1f4e9c",
                line_width=2,
            )
        )
        self.fig_sim = f
        self.src_front = ColumnDataSource({"t": [], "rf": [], "speed": []})
        self.src_chute = ColumnDataSource({"t": [0.0, 3.0], "rf": [0.0, 3.0 * _CHUTE_SPEED_MM_S]})
        g = make_figure(
            r"Front $$r_f - r_0$$ against $$t$$  (fig. 5.3b)", r"$$t$$ (s)", r"$$r_f - r_0$$ (mm)"
        )
        add_glyphs(g, self.src_front, ("line", "t", "rf", dict(
            line_width=3, color="#d35400", legend_label="simulation")))  # fmt: skip
        add_glyphs(g, self.src_chute, ("line", "t", "rf", dict(
            line_dash="dashed", color="#111111", legend_label="0.148 m/s (chute)")))  # fmt: skip
        g.legend.location = "bottom_right"
        self.fig_front = g
        self._build_runner(max_items=16, bar_color="primary", status="No simulation yet.")
        self.run_button = button("Run simulation", self.run_simulation, "primary")
        self.sweep_button = button("Simulate the Table B range of Q", self.run_sweep)
        self._build_player(80, max_width=380)  # fits a phone

    def fit_sim_ranges(self, force: bool = False) -> None:
        """Fit the simulation figure's axes to the steady h(r) and the frame shown."""
        srcs = (self.src_steady_sim, self.src_frame)
        xr, yr = self.sim_ranges
        fit_extent(xr, [s.data["r"] for s in srcs], force)
        fit_extent(yr, [s.data["h"] for s in srcs] + [[_A.h_start * 1e3]], force)

    def _build_plan(self) -> None:
        self.cmap = LinearColorMapper(
            palette=PHI_PALETTE, low=2.5, high=0.0, nan_color=(0, 0, 0, 0)
        )
        f, self.src_plan = image_figure(
            r"Plan view: the spreading disc and $$r_{crit}$$", r"$$x$$ (mm)", r"$$y$$ (mm)",
            self.cmap, colorbar=False, match_aspect=True, height=420,
        )  # fmt: skip
        # the thickness field and the circles move with Q: live (overlay level), over data
        # ranges whose extent does not (the raster's square and the rim), with the legend
        # live above them and its entries drawn from static twins (changed only when the
        # set of circles does)
        circles = {"xs": [], "ys": [], "name": [], "color": [], "dash": []}
        self.src_circles = ColumnDataSource(dict(circles))
        self.src_circle_keys = ColumnDataSource(dict(circles))
        style = dict(line_color="color", line_width=2, line_dash="dash")
        field = next(r for r in f.renderers if r.data_source is self.src_plan)
        live(field, f.multi_line("xs", "ys", source=self.src_circles, **style))
        f.multi_line("xs", "ys", source=self.src_circle_keys, legend_field="name", **style)
        f.legend.location = "top_right"
        live(*f.legend)
        self.fig_plan = f

    def _circles(self, m: Material, r_sim: float | None = None) -> None:
        cz = 1.0  # radii are read as plan-view radii (printed (5.58); see devlog/cone.md)
        s = SteadyCone(self.Q * 1e-6, m)
        fit = self.fit(m)
        items = [
            (PLAN_RIM_MM, "cone rim (basal radius)", "#777777", "solid"),
            (self.r0_mm, "gate", "#333333", "solid"),
            (s.r_crit(fit.h_crit) * 1e3, "r_crit, steady theory", "#1f4e9c", "solid"),
            (float(fit.r_crit(self.Q)), "r_crit, fit of Table B", "#111111", "dashed"),
        ]
        r_sim = r_sim if r_sim is not None else self._last_r_thin()
        if r_sim is not None:
            items.append((r_sim, "r(h < h_start), simulation", "#d35400", "dotdash"))
        xs, ys = zip(*(cp.circle(r, cz) for r, *_ in items), strict=True)
        keys = {"name": [i[1] for i in items], "color": [i[2] for i in items],
                "dash": [i[3] for i in items]}  # fmt: skip
        self.src_circles.data = {"xs": list(xs), "ys": list(ys), **keys}
        nan = [[np.nan]] * len(items)
        set_data(self.src_circle_keys, {"xs": nan, "ys": nan, **keys})  # unchanged: not sent

    def _last_r_thin(self) -> float | None:
        res = self.result
        return None if res is None or res.r_thin is None else res.r_thin * 1e3

    def _plan(self, r_mm: np.ndarray, h_mm: np.ndarray, m: Material) -> None:
        data = cp.plan_image(r_mm, h_mm, 1.0, PLAN_RIM_MM * 1.02)
        # float32 on the wire: half the bytes of each step; 1e-7 of h is far below a colour
        data["image"] = [np.asarray(data["image"][0], dtype=np.float32)]
        self.src_plan.data = data
        self._circles(m)

    def _show_frame(self, res: ConeSimResult, k: int) -> None:
        k = int(np.clip(k, 0, res.t.size - 1))
        cols = cp.frame_columns(res, k)
        self.src_frame.data = cols
        self.fit_sim_ranges()
        q = res.config.Q * 1e6
        self.fig_sim.title.text = (
            f"Simulation h(r, t) at t = {res.t[k]:.2f} s, Q = {q:.4g} cm³/s  (§5.4)"
        )
        self._plan(cols["r"], cols["h"], res.config.material)

    # -- simulation in the background -------------------------------------------------
    def run_simulation(self) -> int:
        """Start a run with the current parameters (superseding any running one)."""
        cfg = self.config()
        self._begin(f"Running Q = {self.Q:g} cm³/s, {cfg.n} cells, {cfg.t_end:g} s …")
        return self.runner.submit(_key(cfg), ConeJob(cfg))

    def run_sweep(self, Qs: tuple[float, ...] = SWEEP_Q, n: int = 100, t_end: float = 12.0) -> int:
        """Simulate r(h < h_start) for the fluxes ``Qs`` (cm³/s) in the background."""
        base = self.config()
        cfgs = [replace(base, Q=q * 1e-6, n=n, t_end=t_end, dt_out=0.5) for q in Qs]
        self._begin(f"Sweeping {len(cfgs)} fluxes ({n} cells, {t_end:g} s each) …")
        return self.runner.submit_many([(_key(c), ConeJob(c)) for c in cfgs], self._on_point)

    def _on_point(self, gen: int, res: ConeSimResult | None) -> None:
        self._schedule(partial(self._point, gen, res))

    def _point(self, gen: int, res: ConeSimResult | None) -> None:
        if not self._current(gen):
            return
        if res is None:
            self._end()
            self.status.object = f"Sweep finished: {len(self.sim_points)} simulated points."
        else:
            self._add_point(res)

    def _add_point(self, res: ConeSimResult) -> None:
        """Add a run's r(h < h_start) to the r_crit plot (at most 32 points kept)."""
        if res.r_thin is not None:
            self.sim_points[round(res.config.Q * 1e6, 3)] = res.r_thin * 1e3
            while len(self.sim_points) > 32:
                self.sim_points.pop(next(iter(self.sim_points)))
        qs = sorted(self.sim_points)
        self.src_simpred.data = {"Q": qs, "r": [self.sim_points[q] for q in qs]}
        self.fit_q_ranges()

    def cancel_simulation(self) -> None:
        self.cancel_run()

    def _show_done(self, res: Any, cached: bool) -> None:
        if not isinstance(res, ConeSimResult):  # a bidisperse run or a fingering scan
            self._show_open(res, cached)  # type: ignore[attr-defined]
            return
        self.result = res
        nt = res.t.size
        self.param.frame.bounds = (0, nt - 1)
        self.player.end = nt - 1
        self.src_front.data = cp.front_columns(res)
        self._add_point(res)
        self._end()
        rt = "not reached" if res.r_thin is None else f"{res.r_thin * 1e3:.1f} mm"
        self.status.object = (
            f"Q = {res.config.Q * 1e6:.4g} cm³/s, t = {res.t[-1]:.1f} s: front at {res.r_front[-1] * 1e3:.1f} mm; layer first "
            f"below h_start at r = {rt}; mass error {res.mass_error:.1e}; "
            f"{res.runtime_s:.2f} s{' (cached)' if cached else ''}."
        )
        if self.frame != nt - 1:
            self.frame = nt - 1  # triggers the frame update
        else:
            self._show_frame(res, nt - 1)
