"""Breaking-wave formation: the 2D solve of part 4 (1.12) from a monotone interface (fig. 9).

A monotone interface between large grains above and small grains below steepens, breaks
(fig. 9a–c) and forms a recirculating breaking size-segregation wave that oscillates and
settles (fig. 9d) to the steady structure of part 4 §2, drawn on top with its shocks, fan
edges and compression edges.  The solve runs in the wave frame (belt configuration, inflow
at H_up upstream and H_down downstream) in the background, with progress and cancel; the
frames are animated with the player.
"""

from __future__ import annotations

import time
from functools import partial
from typing import Any

import numpy as np
import panel as pn
import param
from bokeh.models import ColorBar, ColumnDataSource, LinearColorMapper

from segcore.flux import check_unit
from segcore.numerics.march import check_cells, check_positive
from segcore.numerics.problems import run_problem
from segcore.profiles import LinearProfile
from segcore.waves.breaking import breaking_wave

from ..theme import INK, PHI_PALETTE, fmt
from .base import Scene, slider
from .declared import own_parameters
from .solver_common import BackgroundSolve, FramePlayer, image_data, image_figure, quantity_table
from .stale import StaleMarks

__all__ = ["WaveFormationScene"]

_EXPLANATION = r"""
### Breaking-wave formation

$$\partial_t\phi + \partial_x(\phi\,\hat u(z)) - \partial_z(S_r F(\phi)) = \partial_z(D_r\partial_z\phi)$$
(1.1) with the linear shear û = α + 2(1−α)z − u_wave (2.40), (1.13), in the frame of the
wave. Small particles enter below H_up on the left and below H_down on the right. The thin
lines are the exact steady wave (part 4 §2); the L1 distance to it is given for the last
frame (aligned in x, where the steady position is neutral).
"""


#: The largest 2D run a session may start, as n³·t_end (2n × n cells, steps ∝ n·t_end): the
#: corner of the sliders, n = 128 at t_end = 60 (about a minute of one core).  The URL
#: accepts larger values, which would keep a core busy for hours (n = 2000, t_end = 1000).
MAX_N3T = 128.0**3 * 60.0


def check_work(n: float, t_end: float) -> None:
    """``ValueError`` naming n and t_end when the run exceeds :data:`MAX_N3T`."""
    work = float(n) ** 3 * float(t_end)
    if work > MAX_N3T:
        n_max = int((MAX_N3T / float(t_end)) ** (1 / 3))
        raise ValueError(
            f"n and t_end: n³·t_end = {work:.3g} exceeds the server's limit {MAX_N3T:.3g} "
            f"(n = 128 at t_end = 60; at t_end = {float(t_end):g}, n ≤ {n_max})"
        )


_AXES = (r"$$x$$ (wave frame, dimensionless)", r"$$z$$ (dimensionless)")

#: Seconds between two frames pushed to the plot while a run computes (the last one always).
LIVE_INTERVAL_S = 0.1

#: The times of panels (a)–(d) of fig. 9, part 4; panel (e) is the steady wave.
FIG9_TIMES = (0.0, 0.5, 1.0, 1.5)


class WaveFormationScene(
    StaleMarks, BackgroundSolve, FramePlayer, own_parameters("wave-formation"), Scene
):
    """Animated φ(x, z, t) with the exact steady wave overlaid."""

    fig9 = param.Boolean(
        False, label="fig. 9 panels: t = 0, 0.5, 1, 1.5 and the steady wave (part 4)"
    )

    local_watch = ("gamma", "alpha", "Sr", "t_end", "n", "frame", "fig9")
    explanation = _EXPLANATION
    presets = {
        "Fig. 9: quadratic flux, a lens forms (γ = 0)": {
            "gamma": 0.0,
            "alpha": 0.5,
            "t_end": 20.0,
            "fig9": True,
        },
        "Fig. 12(b): non-convex lens (γ = 0.65)": {"gamma": 0.65, "alpha": 0.5},
        "Fig. 12(c): lens-tail (γ = 0.9)": {"gamma": 0.9, "alpha": 0.5},
    }
    #: snapshots of a run (every t_end/80: 0.25 for t_end = 20, so fig. 9's times are frames)
    n_frames = 80
    _live_token: object = None

    def _build(self) -> None:
        self._build_runner()
        self.mapper = LinearColorMapper(palette=PHI_PALETTE, low=0.0, high=1.0)
        f, self.src_img = image_figure("φ(x, z, t)", *_AXES, self.mapper, height=380)
        self.src_feat = ColumnDataSource({"xs": [], "ys": [], "kind": []})
        f.multi_line("xs", "ys", source=self.src_feat, line_color=INK, line_width=1.5)
        self.fig = f
        self._build_fig9()
        self.figures = [self.fig, *self.fig9_figs]
        self._build_player(120)
        self.summary = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))

    def _build_fig9(self) -> None:
        """Fig. 9 of part 4: the field at t = 0, 0.5, 1, 1.5 and the steady wave (e)."""
        self.fig9_figs, self.fig9_src = [], []
        for k in range(len(FIG9_TIMES) + 1):
            g, src = image_figure(
                f"({'abcde'[k]})", *_AXES, self.mapper, colorbar=False, height=230
            )
            g.visible = False
            self.fig9_figs.append(g)
            self.fig9_src.append(src)
        # (e): the steady exact wave, its shocks and fan edges drawn on the last frame
        self.fig9_figs[-1].multi_line(
            "xs", "ys", source=self.src_feat, line_color=INK, line_width=1.5
        )
        self.fig9_figs[-1].add_layout(ColorBar(color_mapper=self.mapper, title="φ"), "right")

    def _show_fig9(self) -> None:
        """Fill the fig. 9 panels from the result (the frames nearest to t = 0, 0.5, 1, 1.5)."""
        on = bool(self.fig9) and self.result is not None
        for g in self.fig9_figs:
            g.visible = on
        if not on:
            return
        r = self.result
        t = np.asarray(r["history"]["t"])
        hist = np.asarray(r["history"]["phi"])
        frames = [int(np.argmin(np.abs(t - v))) for v in FIG9_TIMES] + [len(t) - 1]
        for j, (k, g, src) in enumerate(zip(frames, self.fig9_figs, self.fig9_src, strict=True)):
            src.data = self._frame_image(hist[k])
            what = "steady wave" if j == len(FIG9_TIMES) else "t"
            g.title.text = f"({'abcde'[j]}) {what} — frame t = {fmt(t[k], 3)}"

    def job_key(self) -> tuple:
        return self.own_key()

    def job(self):
        check_unit("gamma", self.gamma)
        LinearProfile(self.alpha)  # validates α ∈ [0, 1)
        check_positive("Sr", self.Sr)
        check_positive("t", self.t_end)
        check_cells(self.n, "cells in z")
        check_work(self.n, self.t_end)
        kw = dict(n=int(self.n), gamma=self.gamma, alpha=self.alpha, Sr=self.Sr, t=self.t_end,
                  snapshots=self.n_frames)  # fmt: skip
        self._live_token = token = object()  # frames of an older run are not drawn

        def run(progress):
            sol = breaking_wave(gamma=kw["gamma"], alpha=kw["alpha"], Sr=kw["Sr"])
            # the solver's own domain (the steady wave's extent and a margin of 0.6 of its
            # length), given explicitly so that the frames can be drawn while it runs
            x0, x1 = sol.x_range(margin=0.6)
            live = self._live_frames(token, float(x0), float(x1), float(kw["t"]))
            r = run_problem("breaking-wave", progress=progress, on_snapshot=live,
                            x0=float(x0), x1=float(x1), **kw)  # fmt: skip
            feats = [f for f in sol.to_physical().features if f.kind != "boundary"]
            r["features"] = {"xs": [list(f.xi + (r["shift"] or 0.0)) for f in feats],
                             "ys": [list(f.psi) for f in feats],
                             "kind": [f.kind for f in feats]}  # fmt: skip
            return r

        return run

    def _live_frames(self, token: object, x0: float, x1: float, t_end: float) -> Any:
        """``on_snapshot(t, phi)`` of a run: pushes a frame to the plot at most every
        :data:`LIVE_INTERVAL_S` (and the last one), on the document's tick."""
        last = [-1.0]

        def on_snapshot(t: float, phi: np.ndarray) -> None:
            now = time.monotonic()
            if now - last[0] < LIVE_INTERVAL_S and t < t_end:
                return
            last[0] = now
            self._schedule(partial(self._show_live, token, float(t), phi, x0, x1))

        return on_snapshot

    def _cancelled(self, gen: int) -> None:
        """A cancelled run: the plot shows the last finished run again, as its badge says.

        The frames the cancelled run drew while it computed are replaced, and the ones still
        queued are dropped.
        """
        super()._cancelled(gen)
        if self._current(gen):
            self._live_token = None
            if self.result is not None:
                self._show_frame(self.frame)

    def _show_live(self, token: object, t: float, phi: np.ndarray, x0: float, x1: float) -> None:
        """Draw a snapshot of the running solve (part 4 (1.1)) unless a newer run started."""
        if token is not self._live_token:
            return
        self.fig.title.text = f"φ(x, z, t) at t = {t:.2f}  (computing …)"
        self.src_img.data = image_data(phi, x0, x1 - x0)

    def update(self, changed: set[str]) -> None:
        if changed <= {"frame", "fig9"}:
            if self.result is not None and "frame" in changed:
                self._show_frame(self.frame)
            if "fig9" in changed:
                self._show_fig9()
            return
        self.start_run()

    def _show_frame(self, k: int) -> None:
        r = self.result
        hist = np.asarray(r["history"]["phi"])
        k = int(np.clip(k, 0, hist.shape[0] - 1))
        self.src_img.data = self._frame_image(hist[k])
        self.fig.title.text = f"φ(x, z, t) at t = {r['history']['t'][k]:.2f}  ({r['structure']})"

    def _frame_image(self, phi: np.ndarray) -> dict:
        """The image columns of a frame of the result, over its cells' extent in x."""
        x = np.asarray(self.result["field"]["x"])
        dx = x[1] - x[0]
        return image_data(phi, x[0] - dx / 2, x[-1] - x[0] + dx)

    def stale_figures(self) -> list[Any]:
        return list(self.figures)

    def show_result(self, r: dict) -> None:
        self.src_feat.data = r["features"]
        self._show_fig9()
        last = len(r["history"]["t"]) - 1
        self.player.end = last
        self._show_frame(last)
        self.player.value = last  # linked to ``frame``
        rows = [
            ("steady structure", r["structure"]),
            ("L1 distance to the steady wave (last frame)", f"{r['l1_error']:.3e}"),
            ("mass balance (relative)", f"{r['mass_drift']:.1e}"),
            ("run time", f"{r['runtime_s']:.2f} s, {r['steps']} steps"),
        ]
        self.summary.object = quantity_table(rows)

    def sidebar(self) -> list[Any]:
        return [self.preset, *(slider(self, k) for k in ("gamma", "alpha", "Sr", "t_end")),
                pn.widgets.EditableIntSlider.from_param(self.param.n, start=16, end=128, step=4,
                                                        sizing_mode="stretch_width")]  # fmt: skip

    def main(self) -> Any:
        controls = self.run_controls(self.run_button, self.cancel_button, extra=[self.player])
        return self.run_page([self.summary, controls], min_px=600)
