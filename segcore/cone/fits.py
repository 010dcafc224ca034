"""Least-squares fits of the cone experiments (Tables B and C, part 5 of Gajjar's thesis).

* r_crit = kQ + e over Table B (§5.1.3, fig. 5.10); the thesis quotes k = 5.49 and e = 86 mm,
  with k really in mm per (cm³/s) (erratum 1).
* number of fingers = aQ + b over Table B (§5.1.4, fig. 5.11; thesis: 9.7×10⁵ m⁻³ s, +31.8).
* the finger-width statistics of Table C (§5.1.4: "a constant value ~ 18 mm").
* h_crit = (2πkU₀)^{−2/5} (erratum 1 to (5.64)) and the steady-theory slope
  1/(2πU₀ h_start^{5/2}) of (5.63) next to the fitted k.

Confidence intervals are the usual Student-t intervals of ordinary least squares.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from .data import (
    ChannelWidths,
    FingeringRuns,
    load_channel_widths,
    load_fingering_runs,
)
from .material import Material, table_a_material
from .steady import h_crit_from_slope, theory_slope

__all__ = ["LinearFit", "linear_fit", "WidthStats", "width_stats", "ConeFit", "cone_fit"]

# k in mm per (cm³/s) → s m⁻²
_MM_PER_CM3S = 1e-3 / 1e-6


@dataclass(frozen=True)
class LinearFit:
    """y = slope·x + offset by ordinary least squares, with confidence intervals."""

    slope: float
    offset: float
    slope_se: float
    offset_se: float
    slope_ci: tuple[float, float]
    offset_ci: tuple[float, float]
    r2: float
    n: int
    level: float

    def __call__(self, x: np.ndarray | float) -> np.ndarray:
        return self.slope * np.asarray(x, dtype=float) + self.offset

    def band(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Confidence band of the fitted mean line at x (same level)."""
        x = np.asarray(x, dtype=float)
        y = self(x)
        half = self._t * self._s * np.sqrt(1.0 / self.n + (x - self._xm) ** 2 / self._sxx)
        return y - half, y + half

    # hidden helpers for the band
    _t: float = 0.0
    _s: float = 0.0
    _xm: float = 0.0
    _sxx: float = 1.0


def linear_fit(x: np.ndarray, y: np.ndarray, level: float = 0.95) -> LinearFit:
    """Ordinary least squares of y on x with Student-t intervals at ``level``."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError("x and y must be 1-D arrays of equal length")
    n = x.size
    if n < 3:
        raise ValueError(f"need at least 3 points for a fit with intervals, got {n}")
    if not (0.0 < level < 1.0):
        raise ValueError(f"level must lie in (0, 1), got {level}")
    xm, ym = x.mean(), y.mean()
    sxx = float(np.sum((x - xm) ** 2))
    if sxx <= 0:
        raise ValueError("x must not be constant")
    slope = float(np.sum((x - xm) * (y - ym)) / sxx)
    offset = float(ym - slope * xm)
    resid = y - (slope * x + offset)
    s2 = float(np.sum(resid**2) / (n - 2))
    s = np.sqrt(s2)
    se_b = s / np.sqrt(sxx)
    se_a = s * np.sqrt(1.0 / n + xm**2 / sxx)
    t = float(stats.t.ppf(0.5 + level / 2.0, n - 2))
    syy = float(np.sum((y - ym) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / syy if syy > 0 else 1.0
    return LinearFit(
        slope,
        offset,
        float(se_b),
        float(se_a),
        (slope - t * se_b, slope + t * se_b),
        (offset - t * se_a, offset + t * se_a),
        r2,
        n,
        level,
        t,
        float(s),
        float(xm),
        sxx,
    )


@dataclass(frozen=True)
class WidthStats:
    """Finger-width statistics of Table C (mm)."""

    mean_of_means: float
    std_of_means: float
    weighted_mean: float
    pooled_std: float
    n_runs: int
    n_channels: int
    width_vs_Q: LinearFit


def width_stats(widths: ChannelWidths, level: float = 0.95) -> WidthStats:
    """Pooled statistics of the developed-channel widths, and their trend with Q."""
    n = widths.n_channels
    m = widths.mean_width_mm
    s = widths.std_width_mm
    wm = float(np.sum(n * m) / np.sum(n))
    # pooled variance of all channels = within-run + between-run parts
    pooled = float(np.sqrt((np.sum((n - 1) * s**2) + np.sum(n * (m - wm) ** 2)) / (n.sum() - 1)))
    return WidthStats(
        float(m.mean()),
        float(m.std(ddof=1)),
        wm,
        pooled,
        len(widths),
        int(n.sum()),
        linear_fit(widths.Q_cm3s, m, level),
    )


@dataclass(frozen=True)
class ConeFit:
    """The fits of Tables B and C, with the steady-theory numbers beside them."""

    r_crit: LinearFit  # mm vs cm³/s
    fingers: LinearFit  # count vs cm³/s
    widths: WidthStats
    material: Material
    h_crit: float  # m, from k via erratum 1
    h_crit_ci: tuple[float, float]  # m, from the k interval
    theory_slope: float  # s m⁻², 1/(2πU₀h_start^{5/2})
    runs: FingeringRuns
    metric: str = "thesis"

    def to_dict(self) -> dict[str, Any]:
        """The JSON summary used by ``segcore cone-fit``."""
        k = self.r_crit
        f = self.fingers
        return {
            "k_mm_per_cm3s": k.slope,
            "k_ci_mm_per_cm3s": list(k.slope_ci),
            "e_mm": k.offset,
            "e_ci_mm": list(k.offset_ci),
            "r2_r_crit": k.r2,
            "h_crit_mm": self.h_crit * 1e3,
            "h_crit_ci_mm": [self.h_crit_ci[0] * 1e3, self.h_crit_ci[1] * 1e3],
            "fingers_slope_per_cm3s": f.slope,
            "fingers_slope_ci_per_cm3s": list(f.slope_ci),
            "fingers_offset": f.offset,
            "fingers_offset_ci": list(f.offset_ci),
            "h_stop_mm": self.material.h_stop * 1e3,
            "h_start_mm": self.material.h_start * 1e3,
            "U0_SI": self.material.U0,
            "theory_slope_mm_per_cm3s": self.theory_slope / _MM_PER_CM3S,
            "width_mean_mm": self.widths.weighted_mean,
            "width_pooled_std_mm": self.widths.pooled_std,
            "width_slope_mm_per_cm3s": self.widths.width_vs_Q.slope,
            "width_slope_ci_mm_per_cm3s": list(self.widths.width_vs_Q.slope_ci),
            "metric": self.metric,
            "n_runs": k.n,
            "level": k.level,
        }


def cone_fit(
    data: str | Path | None = None,
    material: Material | None = None,
    level: float = 0.95,
    metric: str = "thesis",
) -> ConeFit:
    """Fit Tables B and C (from ``data``: a Table B CSV or a directory; default: package data).

    ``metric`` selects the printed (5.63)–(5.64) or the conical-metric forms for h_crit and the
    theory slope (see :data:`segcore.cone.steady.METRICS`).
    """
    m = table_a_material() if material is None else material
    runs = load_fingering_runs(data)
    try:
        widths = load_channel_widths(data if data is not None and Path(data).is_dir() else None)
    except ValueError:
        widths = load_channel_widths(None)
    kfit = linear_fit(runs.Q_cm3s, runs.r_crit_mm, level)
    ffit = linear_fit(runs.Q_cm3s, runs.n_fingers, level)
    k_si = kfit.slope * _MM_PER_CM3S
    if k_si <= 0:
        raise ValueError("the fitted slope k is not positive; h_crit is undefined")
    lo, hi = (max(v, 1e-12) * _MM_PER_CM3S for v in kfit.slope_ci)
    hc = h_crit_from_slope(k_si, m, metric)
    # h_crit decreases with k: the upper k bound gives the lower h_crit bound
    hc_ci = (h_crit_from_slope(hi, m, metric), h_crit_from_slope(lo, m, metric))
    slope = theory_slope(m, None, metric)
    return ConeFit(kfit, ffit, width_stats(widths, level), m, hc, hc_ci, slope, runs, metric)
