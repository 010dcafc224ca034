"""Steady axisymmetric spreading on a cone: §5.3 of part 5 of Gajjar's thesis.

At leading order in the shallowness ε the flow down the cone is locally a steady uniform chute
flow: μ(I) = tan ζ (5.49), I = I_ζ (5.50) and a Bagnold profile (5.53)

    u_r(z) = (2 I_ζ / 3d) √(ν g cos ζ) (h^{3/2} − (h − z)^{3/2}),

with depth average ū = U₀ h^{3/2} (5.56), U₀ = (2I_ζ/5d)√(νg cos ζ) (5.57).  Mass balance
(5.55) gives Q₀ = Q/2π = r ū h (5.58), hence (5.59a,b)

    h = (Q₀/U₀)^{2/5} r^{−2/5},   ū = (U₀² Q₀³)^{1/5} r^{−3/5},

and the Froude number Fr = ū/√(g h cos ζ) (5.60).  If fingering starts where h reaches a critical
height, Q = (2π U₀ h_crit^{5/2}) r_crit (5.63).  With the fitted slope k of r_crit = kQ + e,
h_crit = (2π k U₀)^{−2/5} (erratum 1 to (5.64)).  SI units throughout.

Metric: §5.3.1 says M = r + O(ε), but (5.6b)/(5.30c) give M = r cos ζ, so the flux per radian
is r cos ζ ū h and (5.58) should read r ū h cos ζ = Q/2π.  ``metric="thesis"`` (default) keeps
the printed forms, which are exact when r is read as the plan-view radius r cos ζ;
``metric="cone"`` uses the slant radius with the conical metric.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .material import Material, table_a_material

__all__ = [
    "METRICS",
    "metric_factor",
    "SteadyCone",
    "check_flux",
    "check_radius",
    "h_crit_from_slope",
    "theory_slope",
    "bagnold_velocity",
]


#: "thesis": (5.58) as printed, r ū h = Q/2π (correct if r is the plan-view radius r cos ζ);
#: "cone": the conical metric M = r cos ζ of (5.6b), r ū h cos ζ = Q/2π with r the slant radius.
METRICS = ("thesis", "cone")


def metric_factor(material: Material, metric: str = "thesis") -> float:
    """cos ζ for the conical metric, 1 for the thesis's (5.58) (new erratum, devlog/cone.md)."""
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {METRICS}, got {metric!r}")
    return float(np.cos(material.zeta)) if metric == "cone" else 1.0


def check_flux(Q: float) -> float:
    """Validate a volume flux Q (m³/s): finite and positive."""
    Q = float(Q)
    if not (np.isfinite(Q) and Q > 0):
        raise ValueError(f"Q must be a positive volume flux in (0, inf), got {Q}")
    return Q


def check_radius(r: np.ndarray | float, name: str = "r") -> np.ndarray:
    """Validate radii (m): finite and positive."""
    r = np.asarray(r, dtype=float)
    if np.any(~np.isfinite(r)) or np.any(r <= 0):
        raise ValueError(f"{name} must be a positive distance from the apex in (0, inf)")
    return r


def bagnold_velocity(material: Material, h: float, z: np.ndarray | float) -> np.ndarray:
    """The Bagnold velocity profile (5.53) at heights 0 ≤ z ≤ h above the base (m/s)."""
    if not (np.isfinite(h) and h >= 0):
        raise ValueError(f"h must be a non-negative thickness in [0, inf), got {h}")
    z = np.asarray(z, dtype=float)
    if np.any(z < 0) or np.any(z > h):
        raise ValueError(f"z must lie in [0, h] = [0, {h}]")
    m = material
    a = 2.0 * m.I_zeta / (3.0 * m.d) * np.sqrt(m.nu * m.g_normal)
    return a * (h**1.5 - (h - z) ** 1.5)  # (5.53), part 5


def theory_slope(material: Material, h_crit: float | None = None, metric: str = "thesis") -> float:
    """Slope dr_crit/dQ = 1/(2π c U₀ h_crit^{5/2}) of (5.63) in s m⁻² (default h_crit = h_start).

    c = 1 as printed, c = cos ζ with the conical metric (see :data:`METRICS`).
    """
    h = material.h_start if h_crit is None else float(h_crit)
    if not (np.isfinite(h) and h > 0):
        raise ValueError(f"h_crit must be a positive thickness in (0, inf), got {h}")
    return 1.0 / (2.0 * np.pi * metric_factor(material, metric) * material.U0 * h**2.5)


def h_crit_from_slope(k: float, material: Material, metric: str = "thesis") -> float:
    """h_crit = (2π c k U₀)^{−2/5} (erratum 1 to (5.64), c as in :func:`theory_slope`), in m."""
    if not (np.isfinite(k) and k > 0):
        raise ValueError(f"k must be a positive slope in (0, inf) s/m², got {k}")
    c = metric_factor(material, metric)
    return float((2.0 * np.pi * c * k * material.U0) ** (-0.4))


@dataclass(frozen=True)
class SteadyCone:
    """The steady axisymmetric state (5.59)–(5.60) for flux Q (m³/s) on a given material.

    Examples
    --------
    >>> s = SteadyCone(15e-6)
    >>> round(float(s.h(0.1)) * 1e3, 3)  # mm
    0.999
    """

    Q: float
    material: Material = field(default_factory=table_a_material)
    metric: str = "thesis"

    def __post_init__(self) -> None:
        check_flux(self.Q)
        metric_factor(self.material, self.metric)

    @property
    def Q0(self) -> float:
        """The constant r ū h of (5.58): Q/2π as printed, Q/(2π cos ζ) for the conical metric."""
        return self.Q / (2.0 * np.pi * metric_factor(self.material, self.metric))

    def h(self, r: np.ndarray | float) -> np.ndarray:
        """Thickness h(r) = (Q₀/U₀)^{2/5} r^{−2/5} (5.59a)."""
        r = check_radius(r)
        return (self.Q0 / self.material.U0) ** 0.4 * r**-0.4

    def u(self, r: np.ndarray | float) -> np.ndarray:
        """Depth-averaged radial velocity ū(r) = (U₀² Q₀³)^{1/5} r^{−3/5} (5.59b)."""
        r = check_radius(r)
        return (self.material.U0**2 * self.Q0**3) ** 0.2 * r**-0.6

    def Fr(self, r: np.ndarray | float) -> np.ndarray:
        """Froude number (U₀³ Q₀²)^{1/5} r^{−2/5}/√(g cos ζ) (5.60)."""
        r = check_radius(r)
        m = self.material
        return (m.U0**3 * self.Q0**2) ** 0.2 * r**-0.4 / np.sqrt(m.g * np.cos(m.zeta))

    def r_at_height(self, h: np.ndarray | float) -> np.ndarray:
        """The radius where the steady layer has thickness h: r = Q₀/(U₀ h^{5/2}) (5.62)."""
        h = np.asarray(h, dtype=float)
        if np.any(~np.isfinite(h)) or np.any(h <= 0):
            raise ValueError("h must be a positive thickness in (0, inf)")
        return self.Q0 / (self.material.U0 * h**2.5)

    def r_crit(self, h_crit: float | None = None) -> float:
        """Critical radius of (5.63) for a critical height (default h_start)."""
        h = self.material.h_start if h_crit is None else h_crit
        return float(self.r_at_height(h))

    def r_stop(self) -> float:
        """Radius where the steady layer thins to h_stop (there Fr = β, the end of (5.59))."""
        return float(self.r_at_height(self.material.h_stop))

    def profiles(self, r: np.ndarray) -> dict[str, np.ndarray]:
        """h, ū and Fr at the radii r (SI), one vectorised evaluation."""
        r = check_radius(r)
        m = self.material
        hh = (self.Q0 / m.U0) ** 0.4 * r**-0.4
        uu = m.U0 * hh**1.5  # (5.56)
        return {"r": r, "h": hh, "u": uu, "Fr": uu / np.sqrt(m.g_normal * hh)}
