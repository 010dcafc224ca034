"""The cone's open questions in the cone scene (part 5 of Gajjar's thesis, §5.3.3 and §5.5).

:class:`ConeOpenViews` is mixed into :class:`app.scenes.cone.ConeScene`.  It adds

* the bidisperse spreading model (5.84)–(5.85), :mod:`segcore.cone.bidisperse`: h(r) and
  φ̄(r) of the last snapshot, and φ̄ at the front and at the gate against time with the exact
  steady value w(φ̄) = φ₀;
* the fingering-onset test of §5.3.3, :mod:`segcore.cone.fingering`: the growth rate of a
  seeded azimuthal mode against the front radius at which it was seeded, with the radius
  where the layer thins below h_start.

Both run in the background through the scene's runner (same submit/callback pattern, the
same progress bar and Cancel button; a newer submission supersedes an older one).  The pure
column builders (:func:`bidisperse_columns`, :func:`fingering_columns`) are what the tests
compare with direct segcore calls.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource, Span

from segcore.cone.bidisperse import BidisperseConfig, BidisperseResult, steady_concentration
from segcore.cone.fingering import FingeringJob, FingeringScan, fingers_fit
from segcore.params import PROBLEMS

from ..figures import make_figure
from .cone_runner import ConeJob
from .solver_common import add_glyphs, button

__all__ = ["ConeOpenViews", "bidisperse_columns", "fingering_columns", "OPEN_PRESETS"]

_BI = PROBLEMS["cone-bidisperse"]
_FG = PROBLEMS["cone-fingering"]


def _declared(problem: Any, name: str, label: str | None = None) -> param.Parameter:
    """A scene parameter from a segcore.params declaration (checks stay in segcore)."""
    p = problem[name]
    lo, hi = p.soft_bounds
    if p.kind == "integer":
        return param.Integer(
            p.default, bounds=(-10, 100_000), softbounds=(lo, hi), label=label or p.label
        )
    return param.Number(
        float(p.default),
        bounds=(-1e3, 1e3),
        softbounds=(lo, hi),
        step=p.step,
        label=label or p.label,
    )


#: Presets of the open questions (scene parameters; "open_study" starts the run).
OPEN_PRESETS: dict[str, dict[str, Any]] = {
    "Bidisperse front (5.84)–(5.85), 70% fines (§5.5)": {
        "Q": 15.0, "bi_phi0": 0.7, "bi_alpha": 0.0, "bi_dzeta": 2.0, "bi_T": 8.0,
        "open_study": "bidisperse",
    },
    "Fingering onset, run 26 of Table B (Q = 12.97 cm³/s, 43 fingers)": {
        "Q": 12.97, "fg_mode": 43, "fg_amp": 0.05, "fg_T": 4.0, "fg_seeds": 4,
        "open_study": "fingering",
    },
}  # fmt: skip


def bidisperse_columns(res: BidisperseResult) -> dict[str, dict[str, Any]]:
    """Plot columns (mm, s) of a bidisperse run: last profile and the front/source history."""
    k = res.t.size - 1
    wet = res.h[k] > 1e-9
    phi = np.where(wet, res.phi[k], np.nan)
    c = res.config
    return {
        "profile": {"r": res.r * 1e3, "h": res.h[k] * 1e3, "phi": phi},
        "history": {
            "t": res.t,
            "phi_front": res.phi_front,
            "phi_source": res.phi_source,
            "r_front": res.r_front * 1e3,
        },
        "steady": {
            "t": [0.0, float(res.t[-1])],
            "phi": [steady_concentration(c.phi0, c.alpha)] * 2,
        },
    }


def fingering_columns(scan: FingeringScan) -> dict[str, dict[str, Any]]:
    """Growth rates σ (1/s) of the seeded mode against the seeding front radius (mm)."""
    thick = [r for r in scan.runs if not r.thin]
    thin = [r for r in scan.runs if r.thin]

    def cols(rs: list[Any]) -> dict[str, Any]:
        return {
            "r": [r.r_front * 1e3 for r in rs],
            "sigma": [r.growth_volume for r in rs],
            "h": [r.h_front * 1e3 for r in rs],
        }

    return {"thick": cols(thick), "thin": cols(thin)}


class ConeOpenViews(param.Parameterized):
    """Parameters, figures and runs of the bidisperse and fingering-onset studies."""

    bi_phi0 = _declared(_BI, "phi0")
    bi_alpha = _declared(_BI, "alpha")
    bi_dzeta = _declared(_BI, "dzeta")
    bi_T = _declared(_BI, "t_end", "bidisperse: simulated time (s)")
    bi_n = _declared(_BI, "n", "bidisperse: cells")
    fg_mode = _declared(_FG, "mode")
    fg_amp = _declared(_FG, "amp")
    fg_n = _declared(_FG, "n")
    fg_theta = _declared(_FG, "n_theta")
    fg_T = param.Number(4.0, bounds=(-1e3, 1e3), softbounds=(0.5, 12.0), step=0.5,
                        label="fingering: last seeding time (s)")  # fmt: skip
    fg_seeds = param.Integer(4, bounds=(-10, 100), softbounds=(1, 12), label="seeding times")
    open_study = param.Selector(
        default="none", objects=["none", "bidisperse", "fingering"], label="open question"
    )

    _open_names = ("open_study",)

    def _build_open(self) -> None:
        self.open_result: BidisperseResult | FingeringScan | None = None
        self._build_bidisperse()
        self._build_fingering()
        self.open_summary = pn.pane.Markdown("", sizing_mode="stretch_width")
        self.bi_button = button("Run bidisperse (5.84)–(5.85)", lambda: self.run_open("bidisperse"))
        self.fg_button = button("Run fingering-onset test", lambda: self.run_open("fingering"))

    def _build_bidisperse(self) -> None:
        """h, φ̄ of the last time and φ̄ at the front and the gate against t, (5.84)–(5.85)."""
        self.src_bi = ColumnDataSource({"r": [], "h": [], "phi": []})
        self.src_bi_hist = ColumnDataSource(
            {"t": [], "phi_front": [], "phi_source": [], "r_front": []}
        )
        self.src_bi_steady = ColumnDataSource({"t": [], "phi": []})
        phi_label = r"$$\bar\phi$$ (volume fraction)"
        f = make_figure("Bidisperse: h and φ̄ at the last time  (5.84)–(5.85)", r"$$r$$ (mm)",
                        r"$$h$$ (mm), " + phi_label)  # fmt: skip
        add_glyphs(f, self.src_bi,
                   ("line", "r", "h", dict(line_width=3, color="#111111", legend_label="h (mm)")),
                   ("line", "r", "phi", dict(line_width=3, color="#d35400",
                                             legend_label="φ̄ (small fraction)")))  # fmt: skip
        self.fig_bi = f
        g = make_figure("Bidisperse: φ̄ at the front and at the gate", r"$$t$$ (s)", phi_label)
        add_glyphs(g, self.src_bi_hist,
                   ("line", "t", "phi_front", dict(line_width=3, color="#8e44ad",
                                                   legend_label="front (large-rich)")),
                   ("line", "t", "phi_source", dict(line_width=3, color="#d35400",
                                                    legend_label="gate")))  # fmt: skip
        add_glyphs(g, self.src_bi_steady, ("line", "t", "phi", dict(
            line_dash="dashed", color="#111111", legend_label="steady w(φ̄) = φ₀")))  # fmt: skip
        g.legend.location = "center_right"
        self.fig_bi_front = g

    def _build_fingering(self) -> None:
        """Growth rate of a seeded mode against the seeding front radius (§5.3.3)."""
        self.src_fg_thick = ColumnDataSource({"r": [], "sigma": [], "h": []})
        self.src_fg_thin = ColumnDataSource({"r": [], "sigma": [], "h": []})
        k = make_figure(
            "Fingering test: growth rate of a seeded mode  (§5.3.3)",
            r"front radius at the seed $$r_f$$ (mm)",
            r"$$\sigma$$ (1/s)",
        )
        add_glyphs(k, self.src_fg_thick, ("scatter", "r", "sigma", dict(
            size=10, color="#1f4e9c", legend_label="seeded at h_f ≥ h_start")))  # fmt: skip
        add_glyphs(k, self.src_fg_thin, ("scatter", "r", "sigma", dict(
            size=10, marker="triangle", color="#c0392b",
            legend_label="seeded at h_f < h_start")))  # fmt: skip
        k.add_layout(Span(location=0.0, dimension="width", line_color="#777777"))
        self.span_fg_thin = Span(
            location=0.0, dimension="height", line_dash="dotted", line_color="#1f4e9c",
            visible=False,
        )  # fmt: skip
        k.add_layout(self.span_fg_thin)
        k.legend.location = "bottom_right"
        self.fig_fing = k

    @property
    def open_figures(self) -> list[Any]:
        return [self.fig_bi, self.fig_bi_front, self.fig_fing]

    def open_card(self) -> Any:
        """The sidebar card of the open questions."""
        from .base import slider

        names = ("bi_phi0", "bi_alpha", "bi_dzeta", "bi_T", "fg_mode", "fg_amp", "fg_T")
        return pn.Card(
            *[slider(self, n) for n in names],
            self.bi_button,
            self.fg_button,
            self.open_summary,
            title="Open questions: bidisperse front, fingering onset",
            collapsed=True,
            sizing_mode="stretch_width",
        )

    # -- jobs ----------------------------------------------------------------------------
    def bidisperse_config(self) -> BidisperseConfig:
        """The bidisperse run set by the sliders (ValueError naming a bad parameter)."""
        v = _BI.values(
            Q=self.Q, t_end=self.bi_T, n=self.bi_n, phi0=self.bi_phi0, alpha=self.bi_alpha,
            dzeta=self.bi_dzeta,
        )  # fmt: skip
        base = replace(
            self.config(), Q=v["Q"] * 1e-6, t_end=v["t_end"], n=v["n"],
            dt_out=max(v["t_end"] / 40.0, 0.05),
        )  # fmt: skip
        return BidisperseConfig(base, v["phi0"], v["alpha"], float(np.radians(v["dzeta"])))

    def fingering_job(self) -> FingeringJob:
        """The fingering-onset scan set by the sliders (ValueError naming a bad parameter)."""
        v = _FG.values(Q=self.Q, mode=self.fg_mode, amp=self.fg_amp, n=self.fg_n,
                       n_theta=self.fg_theta)  # fmt: skip
        if not (np.isfinite(self.fg_T) and 0.5 <= self.fg_T <= 30.0):
            raise ValueError(f"fg_T must be a seeding time in [0.5, 30] s, got {self.fg_T}")
        if not (1 <= self.fg_seeds <= 12):
            raise ValueError(f"fg_seeds must be an integer in [1, 12], got {self.fg_seeds}")
        seeds = tuple(float(t) for t in np.geomspace(0.5, self.fg_T, self.fg_seeds))
        if self.fg_seeds == 1:
            seeds = (float(self.fg_T),)
        # the wedge solver needs the front inside the domain: rim beyond the last front
        base = replace(self.config(), Q=v["Q"] * 1e-6, n=v["n"], R=0.45)
        return FingeringJob(base, seeds, v["mode"], v["amp"], v["n_theta"], window=0.5)

    def run_open(self, study: str) -> int:
        """Start the bidisperse run or the fingering scan in the background."""
        job = self.bidisperse_config() if study == "bidisperse" else self.fingering_job()
        self._begin(f"Running the {study} study at Q = {self.Q:g} cm³/s …")
        return self.runner.submit(("open", study, job), ConeJob(job))

    def _update_open(self, changed: set[str]) -> None:
        if "open_study" in changed and self.open_study != "none":
            self.run_open(self.open_study)

    def _show_open(self, res: Any, cached: bool) -> None:
        """Show a finished bidisperse run or fingering scan (the current generation's)."""
        self.open_result = res
        self._end()
        if isinstance(res, BidisperseResult):
            cols = bidisperse_columns(res)
            self.src_bi.data = cols["profile"]
            self.src_bi_hist.data = cols["history"]
            self.src_bi_steady.data = cols["steady"]
            msg = (
                f"Bidisperse, t = {res.t[-1]:.1f} s: front at {res.r_front[-1] * 1e3:.1f} mm, "
                f"φ̄ front {res.phi_front[-1]:.3f}, gate {res.phi_source[-1]:.3f}; phase mass "
                f"errors {res.mass_error_small:.1e}, {res.mass_error_large:.1e}"
            )
        else:
            cols = fingering_columns(res)
            self.src_fg_thick.data = cols["thick"]
            self.src_fg_thin.data = cols["thin"]
            if res.r_thin is not None:
                self.span_fg_thin.location = res.r_thin * 1e3
                self.span_fg_thin.visible = True
            onset = "no seeded mode grew" if res.onset is None else f"{res.onset * 1e3:.1f} mm"
            n_fit = float(fingers_fit(self.Q))
            msg = (
                f"Fingering test, mode {res.job.mode}: onset {onset}; fig. 5.11 fit "
                f"{n_fit:.1f} fingers at this Q"
            )
        self.status.object = msg + (" (cached)." if cached else ".")
        self.open_summary.object = self.status.object
