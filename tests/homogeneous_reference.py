"""An independent evaluation of the homogeneous-inflow geometry, straight from part 2 §5.

Written from the printed formulas with scalar ``scipy.optimize.brentq`` root finding, without
using :mod:`segcore.inflow`.  It gives, at a fixed ξ, the ψ at which the solution crosses each
feature (so that integrals of the exact solution can be split where it is discontinuous), and
the reference values of ξ_E (5.8) and ξ_F (5.4)/(5.13).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from segcore.flux import Flux


def inflexion(flux: Flux) -> float | None:
    """φ_inf: the sign change of F″ in (φ_max, 1), by a grid scan and brentq."""
    grid = np.linspace(flux.phi_max, 1.0, 4001)
    d2 = flux.d2F(grid)
    idx = np.nonzero(d2 > 1e-12)[0]
    if idx.size == 0 or grid[idx[0]] >= 1.0 - 1e-12:
        return None
    j = int(idx[0])
    return float(brentq(flux.d2F, grid[j - 1], grid[j], xtol=1e-15))


def point_D(flux: Flux) -> float | None:
    """φ_D (3.9): the chord from φ_D to 1 is tangent at 1, F(φ) = F′(1)(φ − 1)."""
    if inflexion(flux) is None:
        return None
    s1 = float(flux.dF(1.0))
    if -s1 < 1e-13:
        return 0.0

    def g(p: float) -> float:
        return float(flux.F(p) - s1 * (p - 1.0))

    # g(0) = F′(1) < 0 and g(φ_inf) > 0 (F lies above its tangent at 1 on [φ_inf, 1])
    return float(brentq(g, 0.0, inflexion(flux), xtol=1e-15))


def image_above(flux: Flux, phi: float) -> float:
    """φ° ∈ [φ_inf, 1] with F′(φ°) = (F(φ) − F(φ°))/(φ − φ°) (3.6), by brentq."""
    pinf = inflexion(flux)

    def h(s: float) -> float:
        return float(flux.F(phi) - flux.F(s) - flux.dF(s) * (phi - s))

    if abs(h(1.0)) < 1e-15:
        return 1.0
    if abs(phi - pinf) < 1e-9 or h(pinf) > 0:
        return pinf  # the image of φ_inf is itself (a triple root of h)
    return float(brentq(h, pinf, 1.0, xtol=1e-15))


def structure(flux: Flux, phi0: float) -> str:
    """The structure by fig. 8 / (5.14)."""
    pinf = inflexion(flux)
    if pinf is None or phi0 <= point_D(flux):
        return "three-shock"
    return "semi-shock-fan" if phi0 < pinf else "fan"


def geometry(flux: Flux, phi0: float, Sr: float) -> dict[str, float]:
    """ξ_F, ξ_E, the fan top φ_top and slopes straight from (5.2)–(5.13)."""
    st = structure(flux, phi0)
    F0 = float(flux.F(phi0))
    out: dict[str, float] = {"structure": st}  # type: ignore[dict-item]
    if st == "three-shock":
        out["xi_F"] = phi0 * (1 - phi0) / (Sr * F0)  # (5.4a)
        out["sA"] = Sr * F0 / (1 - phi0)  # (5.2)
        out["sB"] = Sr * F0 / phi0  # (5.3)
        return out
    top = image_above(flux, phi0) if st == "semi-shock-fan" else phi0
    out["phi_top"] = top
    out["xi_E"] = phi0 / (Sr * (F0 - phi0 * float(flux.dF(top))))  # (5.8a)
    out["psi_E"] = -Sr * float(flux.dF(top)) * out["xi_E"]  # (5.8b)
    c1 = -Sr * float(flux.dF(1.0))
    out["xi_F"] = phi0 / c1 if c1 > 1e-14 else np.inf  # (5.13a); infinitely wide fan if F′(1) = 0
    out["sB"] = Sr * F0 / phi0
    return out


def ef_point(flux: Flux, phi0: float, Sr: float, top: float, xi: float) -> tuple[float, float]:
    """(φ, ψ) on EF at a given ξ: φ₀ = S_r ξ (F(φ) − φF′(φ)) (5.12a), ψ by (5.12b)."""

    def g(p: float) -> float:
        return float(Sr * xi * (flux.F(p) - p * flux.dF(p)) - phi0)

    ph = float(brentq(g, top, 1.0, xtol=1e-15))
    return ph, float(-Sr * flux.dF(ph) * xi)


def crossings(flux: Flux, phi0: float, Sr: float, xi: float) -> list[float]:
    """ψ of every feature crossing at ξ (sorted, inside (0, 1))."""
    g = geometry(flux, phi0, Sr)
    pts: list[float] = []
    if xi >= g["xi_F"]:
        pts.append(phi0)  # FG (5.5)
    elif g["structure"] == "three-shock":
        pts += [g["sA"] * xi, 1 - g["sB"] * xi]
    else:
        pts.append(-Sr * float(flux.dF(1.0)) * xi)  # fan edge AF (5.7)
        if xi <= g["xi_E"]:
            pts += [-Sr * float(flux.dF(g["phi_top"])) * xi, 1 - g["sB"] * xi]
        else:
            pts.append(ef_point(flux, phi0, Sr, g["phi_top"], xi)[1])
    return sorted(p for p in pts if 0.0 < p < 1.0)


def piecewise_integral(fn, breaks: list[float], lo: float, hi: float, order: int = 48) -> float:
    """∫_lo^hi fn(ψ) dψ by Gauss–Legendre on each piece between ``breaks``.

    Each piece is mapped by ψ = a + (b − a)(3t² − 2t³), whose Jacobian 6t(1 − t) vanishes at
    both ends, so that square-root endpoint behaviour (a fan edge at φ_inf, where F″ = 0)
    becomes smooth and the rule stays accurate to ~1e-13.
    """
    x, w = np.polynomial.legendre.leggauss(order)
    t = 0.5 * (x + 1.0)
    u = t * t * (3.0 - 2.0 * t)
    jac = 6.0 * t * (1.0 - t) * 0.5 * w
    edges = [lo] + [b for b in breaks if lo < b < hi] + [hi]
    total = 0.0
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        if b <= a:
            continue
        total += (b - a) * float(np.sum(jac * fn(a + (b - a) * u)))
    return total


def exact_cell_averages(sol, flux: Flux, phi0: float, Sr: float, xi: float, n: int) -> np.ndarray:
    """Cell averages of sol.phi(ξ, ·) on n equal cells, each cell split at the crossings."""
    br = np.array(crossings(flux, phi0, Sr, xi))
    edges = np.linspace(0.0, 1.0, n + 1)
    knots = np.unique(np.concatenate([edges, br]))
    a, b = knots[:-1], knots[1:]
    cell = np.minimum(np.searchsorted(edges, 0.5 * (a + b)) - 1, n - 1)
    x, w = np.polynomial.legendre.leggauss(8)
    pts = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * x[None, :]
    vals = sol.phi(np.full_like(pts, xi), pts)
    piece = 0.5 * (b - a) * (vals @ w)
    return np.bincount(cell, weights=piece, minlength=n) * n
