"""Pure plotting data of the cone scene (part 5 of Gajjar's thesis): segcore → column dicts.

Nothing here touches Panel or Bokeh: the functions map the steady theory (§5.3), the fits of
Tables B and C and a simulation result (§5.4) to dictionaries of arrays that the scene pushes
into its ``ColumnDataSource`` objects and that the tests assert on.  Lengths in mm, speeds in
mm/s, fluxes in cm³/s (the units of the tables).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from segcore.cone.data import FingeringRuns
from segcore.cone.fits import ConeFit
from segcore.cone.material import Material
from segcore.cone.simulation import ConeSimResult
from segcore.cone.steady import SteadyCone, theory_slope

__all__ = [
    "steady_columns",
    "table_b_columns",
    "fit_lines",
    "fingers_columns",
    "frame_columns",
    "front_columns",
    "plan_image",
    "circle",
]

ColumnData = dict[str, Any]

#: Radii (m) at which the steady profiles are drawn: gate to rim.
R_MIN, R_MAX = 0.02, 0.5084


def steady_columns(Q_cm3s: float, material: Material, n: int = 300) -> ColumnData:
    """h (mm), ū (mm/s) and Fr of (5.59)–(5.60) on n radii (mm) from 20 mm to the rim."""
    s = SteadyCone(Q_cm3s * 1e-6, material)
    p = s.profiles(np.linspace(R_MIN, R_MAX, int(n)))
    return {"r": p["r"] * 1e3, "h": p["h"] * 1e3, "u": p["u"] * 1e3, "Fr": p["Fr"]}


def table_b_columns(runs: FingeringRuns) -> ColumnData:
    """Table B: flux, r_crit and its error bar ends (mm), number of fingers, run number."""
    return {
        "Q": runs.Q_cm3s,
        "r_crit": runs.r_crit_mm,
        "lo": runs.r_crit_mm - runs.r_crit_err_mm,
        "hi": runs.r_crit_mm + runs.r_crit_err_mm,
        "n_fingers": runs.n_fingers,
        "run": runs.run,
    }


def fit_lines(fit: ConeFit, material: Material, Q_max: float = 40.0) -> dict[str, ColumnData]:
    """The Table B fit r = kQ + e with its band, and the steady-theory lines (5.63), in mm.

    ``theory_start``: slope 1/(2πU₀h_start^{5/2}); ``theory_crit``: with h_crit from k.
    """
    Q = np.linspace(0.0, Q_max, 81)
    lo, hi = fit.r_crit.band(Q)
    k_start = theory_slope(material) * 1e-3  # s m⁻² → mm per (cm³/s)
    k_crit = theory_slope(material, fit.h_crit) * 1e-3
    return {
        "fit": {"Q": Q, "r": fit.r_crit(Q), "lo": lo, "hi": hi},
        "theory_start": {"Q": Q, "r": k_start * Q},
        "theory_crit": {"Q": Q, "r": k_crit * Q},
    }


def fingers_columns(fit: ConeFit, Q_max: float = 40.0) -> ColumnData:
    """The least-squares line of the number of fingers against Q (fig. 5.11)."""
    Q = np.linspace(0.0, Q_max, 41)
    return {"Q": Q, "n": fit.fingers(Q)}


def frame_columns(res: ConeSimResult, k: int) -> ColumnData:
    """h (mm) and ū (mm/s) against r (mm) at snapshot k of a simulation."""
    k = int(np.clip(k, 0, res.t.size - 1))
    return {"r": res.r * 1e3, "h": res.h[k] * 1e3, "u": res.u[k] * 1e3}


def front_columns(res: ConeSimResult) -> ColumnData:
    """Front position r_f − r₀ (mm) and speed (mm/s) against t (s) (fig. 5.3b)."""
    return {
        "t": res.t,
        "rf": (res.r_front - res.config.r0) * 1e3,
        "speed": res.front_speed * 1e3,
    }


def circle(radius_mm: float, cos_zeta: float, n: int = 181) -> tuple[np.ndarray, np.ndarray]:
    """Plan-view (overhead) circle of a slant radius: horizontal radius r cos ζ (5.5)."""
    th = np.linspace(0.0, 2 * np.pi, n)
    rho = radius_mm * cos_zeta
    return rho * np.cos(th), rho * np.sin(th)


def plan_image(
    r_mm: np.ndarray, h_mm: np.ndarray, cos_zeta: float, extent_mm: float, n: int = 140
) -> ColumnData:
    """Overhead raster of the thickness h(r) (mm) on the cone, NaN where dry.

    A point at horizontal distance ρ from the apex is at slant radius r = ρ/cos ζ (5.5).
    """
    x = np.linspace(-extent_mm, extent_mm, int(n))
    X, Y = np.meshgrid(x, x)
    r = np.hypot(X, Y) / cos_zeta
    img = np.interp(r, r_mm, h_mm, left=np.nan, right=np.nan)
    img = np.where(img > 1e-3, img, np.nan)
    return {
        "image": [img],
        "x": [-extent_mm],
        "y": [-extent_mm],
        "dw": [2 * extent_mm],
        "dh": [2 * extent_mm],
    }
