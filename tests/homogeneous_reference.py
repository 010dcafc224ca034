"""An independent evaluation of the homogeneous-inflow geometry, straight from part 2 §5.

Written from the printed formulas with scalar ``scipy.optimize.brentq`` root finding, without
using :mod:`segcore.inflow`.  It gives, at a fixed ξ, the ψ at which the solution crosses each
feature (so that integrals of the exact solution can be split where it is discontinuous), and
the reference values of ξ_E (5.8) and ξ_F (5.4)/(5.13).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from segcore.flux import CubicFlux, Flux, QuarticFlux, TunuguntlaFlux


def rates(flux: Flux, p: float) -> tuple[float, float]:
    """(F/(1 − φ), F/φ), the rise and fall rates (3.1), with the factor φ(1 − φ) cancelled
    by hand for the shipped families so that φ → 0, 1 (even sub-normal φ) stays exact."""
    if isinstance(flux, CubicFlux):  # (3.4)
        q = flux.A * (1 - flux.gamma * p)
    elif isinstance(flux, QuarticFlux):
        q = flux.A * (1 - flux.gamma * p) ** 2
    elif isinstance(flux, TunuguntlaFlux):
        q = flux.A / (1 + (flux.r - 1) * p)
    else:
        F = float(flux.F(p))
        return F / (1 - p), F / p
    return q * p, q * (1 - p)


def dF1(flux: Flux) -> float:
    """F′(1); for the cubic (3.4) written out, F′(1) = −A_γ(1 − γ), free of cancellation."""
    if isinstance(flux, CubicFlux):
        return -flux.A * (1.0 - flux.gamma)
    return float(flux.dF(1.0))


def G(flux: Flux, p: float) -> float:
    """F(φ) − φF′(φ) (5.12); for the cubic, A_γφ²[(1 − γφ) + γ(1 − φ)] by expanding (3.4)."""
    if isinstance(flux, CubicFlux):
        g = flux.gamma
        return flux.A * p * p * ((1.0 - g * p) + g * (1.0 - p))
    return float(flux.F(p) - p * flux.dF(p))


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
    s1 = dF1(flux)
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
    down, up = rates(flux, phi0)  # F(φ₀)/(1 − φ₀), F(φ₀)/φ₀
    out: dict[str, float] = {"structure": st}  # type: ignore[dict-item]
    if st == "three-shock":
        out["xi_F"] = 1 / (Sr * (down + up))  # (5.4a) = φ₀(1 − φ₀)/(S_r F(φ₀))
        out["sA"] = Sr * down  # (5.2)
        out["sB"] = Sr * up  # (5.3)
        return out
    top = image_above(flux, phi0) if st == "semi-shock-fan" else phi0
    out["phi_top"] = top
    dtop = dFq(flux, 1.0 - top)  # F′(φ_top)
    out["xi_E"] = 1 / (Sr * (up - dtop))  # (5.8a) divided by φ₀
    out["psi_E"] = -Sr * dtop * out["xi_E"]  # (5.8b)
    c1 = -Sr * dF1(flux)
    out["xi_F"] = phi0 / c1 if c1 > 0 else np.inf  # (5.13a); infinitely wide fan if F′(1) = 0
    out["sB"] = Sr * up
    return out


def dFq(flux: Flux, q: float) -> float:
    """F′(1 − q); for the cubic, expanded from (3.4): A_γ[3γq² + (2 − 4γ)q − (1 − γ)]."""
    if isinstance(flux, CubicFlux):
        g = flux.gamma
        return flux.A * (3 * g * q * q + (2 - 4 * g) * q - (1 - g))
    if isinstance(flux, QuarticFlux):  # F = Aφ(1 − φ)u², u = 1 − γφ = (1 − γ) + γq
        u = (1 - flux.gamma) + flux.gamma * q
        return flux.A * ((2 * q - 1) * u * u - 2 * flux.gamma * (1 - q) * q * u)
    return float(flux.dF(1.0 - q))


def Gq(flux: Flux, q: float) -> float:
    """G(1 − q) = F − φF′ at φ = 1 − q; for the cubic A_γ(1 − q)²[(1 − γ) + 2γq]."""
    if isinstance(flux, CubicFlux):
        g = flux.gamma
        return flux.A * (1 - q) ** 2 * ((1 - g) + 2 * g * q)
    if isinstance(flux, QuarticFlux):  # F − φF′ = Aφ²u(u + 2γ(1 − φ))
        u = (1 - flux.gamma) + flux.gamma * q
        return flux.A * (1 - q) ** 2 * u * (u + 2 * flux.gamma * q)
    return G(flux, 1.0 - q)


def ef_point(flux: Flux, phi0: float, Sr: float, top: float, xi: float) -> tuple[float, float]:
    """(φ, ψ) on EF at a given ξ: φ₀ = S_r ξ (F(φ) − φF′(φ)) (5.12a), ψ by (5.12b).

    Solved for q = 1 − φ, which keeps its relative precision when φ → 1.
    """

    def g(q: float) -> float:
        return float(Sr * xi * Gq(flux, q) - phi0)

    q = float(brentq(g, 0.0, 1.0 - top, xtol=1e-300, rtol=1e-15, maxiter=500))
    return 1.0 - q, float(-Sr * dFq(flux, q) * xi)


def crossings(flux: Flux, phi0: float, Sr: float, xi: float) -> list[float]:
    """ψ of every feature crossing at ξ (sorted, inside (0, 1))."""
    g = geometry(flux, phi0, Sr)
    pts: list[float] = []
    if xi >= g["xi_F"]:
        pts.append(phi0)  # FG (5.5)
    elif g["structure"] == "three-shock":
        pts += [g["sA"] * xi, 1 - g["sB"] * xi]
    else:
        pts.append(-Sr * dF1(flux) * xi)  # fan edge AF (5.7)
        if xi <= g["xi_E"]:
            pts += [-Sr * dFq(flux, 1.0 - g["phi_top"]) * xi, 1 - g["sB"] * xi]
        elif 1.0 - g["phi_top"] > 0.0:  # (a fan narrower than one ulp of φ has no EF)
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
