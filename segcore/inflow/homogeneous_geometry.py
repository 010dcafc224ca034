"""Geometry of the homogeneous-inflow solutions: structure choice, slopes and named points.

Gajjar & Gray (2014), *Asymmetric flux models for particle-size segregation in granular
avalanches*, J. Fluid Mech. 757 (part 2 of the reference), §5 and fig. 8.

For an inflow of homogeneous concentration φ₀ (5.1) the steady solution of (4.3) has one of
three structures (fig. 8), chosen by φ₀ against φ_D (3.9) and φ_inf (3.5):

- ``"three-shock"`` for a convex flux, or φ₀ ≤ φ_D (§5.1, (5.2)–(5.5));
- ``"semi-shock-fan"`` for φ_D < φ₀ < φ_inf (§5.2, (5.6)–(5.13));
- ``"fan"`` for φ₀ ≥ φ_inf (§5.3).

On the two boundaries the neighbouring structures coincide (the fan of the semi-shock
structure has zero width at φ₀ = φ_D, and the semi-shock is the fan edge at φ₀ = φ_inf), so
the choice there only names the solution.  Everything here is vectorised over φ₀ and uses
the closed forms of the cubic (3.4) where they exist, otherwise bracketed root finding.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._typing import FloatArray
from ..flux import CubicFlux, Flux, defined, vbisect

__all__ = [
    "STRUCTURES",
    "nonconvex_points",
    "structure_codes",
    "upper_image",
    "slopes",
    "shock_distances",
    "tangent_intercept",
    "dF_accurate",
    "minus_dF1",
]


#: The structure names, indexed by the integer codes of :func:`structure_codes`.
STRUCTURES = ("three-shock", "semi-shock-fan", "fan")


def minus_dF1(flux: Flux) -> float:
    """−F′(1) = G(1), the large-particle rise rate at φ = 1 (3.1a) and ψ-slope of AF (5.7).

    Exact A_γ(1 − γ) for the cubic.  For any other flux a value below 1e-10 max|F′| is
    returned as 0: F − φF′ cannot be resolved near φ = 1 in double precision then, and the
    fan is infinitely wide to working precision (ξ_F > 10¹⁰ ξ_E).
    """
    if isinstance(flux, CubicFlux):
        return flux.A * (1.0 - flux.gamma)
    v = -float(flux.dF(1.0))
    return v if v > 1e-10 * flux.max_abs_dF else 0.0


def nonconvex_points(flux: Flux) -> tuple[float | None, float | None]:
    """(φ_D, φ_inf) of a flux, or (None, None) when −S_r F is convex.

    φ_D (3.9) solves F(φ_D) = F′(1)(φ_D − 1); it is 0 when F′(1) = 0 (the cubic at γ = 1).
    """
    if flux.convex:
        return None, None
    pinf = defined(flux.phi_inf, "phi_inf")
    if isinstance(flux, CubicFlux):
        return defined(flux.phi_D, "phi_D"), pinf  # (3.9), (3.5)
    if minus_dF1(flux) == 0.0:
        return 0.0, pinf
    return defined(flux.phi_D, "phi_D"), pinf


def structure_codes(flux: Flux, phi0: ArrayLike) -> NDArray[np.int_]:
    """Integer structure codes (0, 1, 2 ↔ :data:`STRUCTURES`) for inflow concentrations φ₀.

    φ₀ ≤ φ_D → three shocks (5.14); φ_D < φ₀ < φ_inf → semi-shock and fan; φ₀ ≥ φ_inf → fan
    (fig. 8 caption).
    """
    p = np.asarray(phi0, dtype=float)
    pD, pinf = nonconvex_points(flux)
    if pD is None:
        return np.zeros(p.shape, dtype=int)
    code = np.where(p <= pD, 0, np.where(p < pinf, 1, 2))
    return code.astype(int)


def upper_image(flux: Flux, phi: ArrayLike) -> FloatArray:
    """Image point φ° ∈ [φ_inf, 1] of φ ∈ [φ_D, φ_inf] (3.6).

    The chord from φ to φ° is tangent to F at φ°.  Closed form (3.7) for the cubic;
    otherwise the root of F(φ) − F(s) − F′(s)(φ − s) = 0 bracketed in [φ_inf, 1].
    """
    p = np.asarray(phi, dtype=float)
    if isinstance(flux, CubicFlux):
        g = flux.gamma
        return np.clip(0.5 * ((1.0 + g) / g - p), 0.0, 1.0)  # (3.7)
    pinf = defined(flux.phi_inf, "phi_inf")

    def h(s: FloatArray) -> FloatArray:
        return flux.F(p) - flux.F(s) - flux.dF(s) * (p - s)

    lo = np.full_like(p, pinf)
    hi = np.ones_like(p)
    root = vbisect(h, lo, hi)
    # within round-off of φ_inf, h(φ_inf) loses its sign: use the local (cubic) image
    # φ° ≈ φ_inf + (φ_inf − φ)/2, exact for the cubic (3.7)
    near = h(lo) >= 0
    return np.where(near, np.minimum(pinf + 0.5 * np.maximum(pinf - p, 0.0), 1.0), root)


def dF_accurate(flux: Flux, phi: ArrayLike) -> FloatArray:
    """F′(φ), for the cubic in the form A[(1 − φ)(1 − 3γφ) − (1 − γ)φ], exact at φ = 1."""
    p = np.asarray(phi, dtype=float)
    if isinstance(flux, CubicFlux):
        g = flux.gamma
        return flux.A * ((1.0 - p) * (1.0 - 3.0 * g * p) - (1.0 - g) * p)
    return flux.dF(p)


def tangent_intercept(flux: Flux, phi: ArrayLike) -> FloatArray:
    """G(φ) = F(φ) − φF′(φ), the denominator of (5.8) and (5.12).

    For the cubic G = A_γ φ²(1 + γ − 2γφ).  G(1) = −F′(1).
    """
    p = np.asarray(phi, dtype=float)
    if isinstance(flux, CubicFlux):
        g = flux.gamma
        # 1 + γ − 2γφ written as (1 − γφ) + γ(1 − φ): exact A_γ(1 − γ) at φ = 1
        return flux.A * p * p * ((1.0 - g * p) + g * (1.0 - p))
    return flux.F(p) - p * flux.dF(p)


def _lower_rate(flux: Flux, p: FloatArray) -> FloatArray:
    """F(φ)/(1 − φ) with its limit −F′(1) at φ = 1 (the large-particle rise rate (3.1a))."""
    if isinstance(flux, CubicFlux):
        return flux.A * p * (1.0 - flux.gamma * p)
    one_m = 1.0 - p
    ok = one_m > 1e-7
    safe = np.where(ok, one_m, 1.0)
    one = np.ones_like(p)
    limit = -flux.dF(one) + 0.5 * flux.d2F(one) * one_m  # Taylor series about φ = 1
    return np.where(ok, flux.F(np.where(ok, p, 0.5)) / safe, limit)


def _upper_rate(flux: Flux, p: FloatArray) -> FloatArray:
    """F(φ)/φ with its limit F′(0) at φ = 0 (the small-particle fall rate (3.1b))."""
    if isinstance(flux, CubicFlux):
        return flux.A * (1.0 - p) * (1.0 - flux.gamma * p)
    ok = p > 1e-7
    safe = np.where(ok, p, 1.0)
    zero = np.zeros_like(p)
    limit = flux.dF(zero) + 0.5 * flux.d2F(zero) * p  # Taylor series about φ = 0
    return np.where(ok, flux.F(np.where(ok, p, 0.5)) / safe, limit)


def slopes(flux: Flux, phi0: ArrayLike, Sr: float) -> dict[str, FloatArray]:
    """The straight-line slopes in (ξ, ψ) of every structure, vectorised over φ₀.

    Returns
    -------
    dict
        ``code`` (structure codes); ``sA`` — AF, ψ = sA ξ (5.2); ``sB`` — BF/BE,
        ψ = 1 − sB ξ (5.3); ``c1`` — the φ = 1 characteristic (lower fan edge),
        ψ = c1 ξ (5.7); ``phi_top`` — φ₀° (semi-shock-fan), φ₀ (fan) or NaN (three shocks);
        ``cE`` — AE, ψ = cE ξ (5.6), NaN for three shocks.
    """
    p = np.asarray(phi0, dtype=float)
    code = structure_codes(flux, p)
    sA = Sr * _lower_rate(flux, p)  # (5.2)
    sB = Sr * _upper_rate(flux, p)  # (5.3)
    c1 = np.full_like(p, Sr * minus_dF1(flux))  # −S_r F′(1), (5.7) at φ = 1
    top = np.full_like(p, np.nan)
    semi = code == 1
    if np.any(semi):
        top[semi] = upper_image(flux, p[semi])  # φ₀° (3.6)
    top = np.where(code == 2, p, top)
    nz = code > 0
    cE = np.full_like(p, np.nan)
    if np.any(nz):
        cE[nz] = -Sr * dF_accurate(flux, top[nz])  # (5.6); φ₀ replaces φ₀° in §5.3
    return {"code": code, "sA": sA, "sB": sB, "c1": c1, "phi_top": top, "cE": cE}


def _safe_recip(d: FloatArray, num: FloatArray | float = 1.0) -> FloatArray:
    """num/d where d > 0, +inf where d ≤ 0 (no floating-point warnings)."""
    d = np.asarray(d, dtype=float)
    num_a = np.broadcast_to(np.asarray(num, dtype=float), d.shape)
    out = np.full(d.shape, np.inf)
    np.divide(num_a, d, out=out, where=d > 0)
    return out


def shock_distances(flux: Flux, phi0: ArrayLike, Sr: float) -> dict[str, FloatArray]:
    """ξ_F (5.4)/(5.13)/(5.14) and E = (ξ_E, ψ_E) (5.8), vectorised over φ₀.

    ξ_E and ψ_E are NaN for the three-shock structure (no point E).  ξ_F is +inf when
    F′(1) = 0 and φ₀ > φ_D (the fan is infinitely wide, e.g. the cubic at γ = 1).
    """
    s = slopes(flux, phi0, Sr)
    p = np.asarray(phi0, dtype=float)
    code = s["code"]
    three = code == 0
    # (5.4a): ξ_F = φ₀(1−φ₀)/(S_r F(φ₀)) = 1/(sA + sB), free of 0/0 at φ₀ = 0 and 1
    xi_F3 = _safe_recip(s["sA"] + s["sB"])
    # (5.13a): ξ_F = φ₀/(−S_r F′(1))
    xi_Ff = _safe_recip(s["c1"], p)
    xi_F = np.where(three, xi_F3, xi_Ff)
    # (5.8a): ξ_E = φ₀/(S_r(F(φ₀) − φ₀F′(φ₀°))) = 1/(sB + cE)
    with np.errstate(invalid="ignore"):
        denom = np.where(three, 1.0, s["sB"] + np.where(three, 0.0, s["cE"]))
    xi_E = np.where(three, np.nan, _safe_recip(denom))
    finite_E = np.isfinite(xi_E)
    psi_E = np.full_like(p, np.nan)
    psi_E[finite_E] = s["cE"][finite_E] * xi_E[finite_E]  # (5.8b)
    psi_E = np.where(~three & ~finite_E, 1.0, psi_E)
    return {**s, "xi_F": xi_F, "psi_F": p.copy(), "xi_E": xi_E, "psi_E": psi_E}
