"""The oscillatory shear box: segregation time, steady profile and displacements per cycle.

van der Vaart, Gajjar, Epely-Chauvin, Andreini, Gray & Ancey (2015), *Underlying asymmetry
within particle size segregation*, PRL 114, 238001 (part 3 of the reference), and §3.2.

- :func:`segregation_time`: with D_r = 0, (3.6) is the graded problem of part 2 §6 with
  ξ ↔ t̂, ψ ↔ ẑ and Φ = 1 − ψ_A (small particles on top), so t̂_s(Φ) = ξ_F: (3.7)–(3.8) for
  Φ ≤ Φ_c, the (6.24) branch for Φ > Φ_c (3.9), and (3.10) for the quadratic.  It reuses
  :func:`segcore.inflow.graded_geometry.xi_F_of`.
- :func:`steady_profile`: the steady segregation–remixing balance (3.12), z = C − (D_r/S_r)
  ∫dφ/F (3.13)–(3.15), with C fixed by ∫₀¹ φ dẑ = Φ through the extended solution
  (3.17)–(3.18).  Closed form (3.14)/(3.15) for the cubic and quadratic, quadrature otherwise.
- :func:`displacement_per_cycle`: eq. (5) of the letter.
"""

from __future__ import annotations

import math
from typing import TypeGuard

import numpy as np
from numpy.typing import ArrayLike
from scipy import integrate, optimize
from scipy.interpolate import CubicHermiteSpline

from ._typing import FloatArray
from .flux import CubicFlux, Flux, resolve_flux, vbisect
from .inflow.graded import transition_psiA
from .inflow.graded_geometry import xi_F_of

__all__ = [
    "segregation_time",
    "Phi_c",
    "steady_profile",
    "SteadyProfile",
    "displacement_per_cycle",
    "G_integral",
]


def _flux(kappa: float | None, flux: Flux | None) -> Flux:
    return resolve_flux(kappa, flux, name="kappa")


def _positive(name: str, v: float) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive number, got {v!r}") from None
    if not (math.isfinite(x) and x > 0):
        raise ValueError(f"{name} must be > 0 (a finite positive number), got {v!r}")
    return x


def _check_Phi(Phi: ArrayLike) -> FloatArray:
    P = np.asarray(Phi, dtype=float)
    if not np.all(np.isfinite(P) & (P >= 0.0) & (P <= 1.0)):
        raise ValueError(f"Phi must lie in [0, 1], got {Phi!r}")
    return P


def Phi_c(kappa: float | None = None, flux: Flux | None = None) -> float | None:
    """Critical small-particle fraction Φ_c = 1 − ψ_A(6.26) (3.9); None for convex F."""
    pa = transition_psiA(flux=_flux(kappa, flux))
    return None if pa is None else 1.0 - pa


def segregation_time(
    Phi: ArrayLike, Sr: float = 1.0, kappa: float | None = None, flux: Flux | None = None
) -> FloatArray | float:
    """Final segregation time t̂_s(Φ) of the non-diffuse shear box (3.7)–(3.10), vectorised.

    ``inf`` where the large-particle rise rate vanishes at φ = 1 (κ = 1, Φ > Φ_c).
    Φ = 0 always lies on the shock branch Φ ≤ Φ_c (also at κ = 1, where Φ_c = 0), and
    there t̂_s is the limit of (3.7)–(3.8), 1/(S_r F′(0)) (16/27 for the cubic at κ = 1,
    S_r = 1), which is also the κ → 1 limit at Φ = 0.
    """
    f = _flux(kappa, flux)
    Sr = _positive("Sr", Sr)
    P = _check_Phi(Phi)
    t = xi_F_of(f, 1.0 - np.atleast_1d(P), Sr).reshape(P.shape)  # Φ = 1 − ψ_A
    # Φ = 0, 1 give the one-sided limits, continuous with (3.7)/(3.10) (1/S_r, quadratic);
    # at Φ = 0 the shock-branch limit holds for every flux: ξ_F → ξ_B = 1/(S_r F′(0)) (6.3)
    t = np.where(P == 0.0, 1.0 / (Sr * float(f.dF(0.0))), t)
    return float(t) if t.ndim == 0 else t


def displacement_per_cycle(
    phi: ArrayLike, Sr: float = 1.0, kappa: float | None = None, flux: Flux | None = None
) -> tuple[FloatArray, FloatArray]:
    """|Δẑ_l| = S_r F/(1−φ) and |Δẑ_s| = S_r F/φ (eq. 5 of the letter), with their limits."""
    f = _flux(kappa, flux)
    Sr = _positive("Sr", Sr)
    p = np.asarray(phi, dtype=float)
    if not np.all(np.isfinite(p) & (p >= 0.0) & (p <= 1.0)):
        raise ValueError(f"phi must lie in [0, 1], got {phi!r}")
    return np.abs(f.w_large(p, Sr)), np.abs(f.w_small(p, Sr))


# ---------------------------------------------------------------------------------------
# steady segregation–remixing balance (3.12)–(3.18)
# ---------------------------------------------------------------------------------------


def _log_sigmoid(x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(ln φ, ln(1−φ)) for φ = 1/(1+e^{−x}), without cancellation."""
    with np.errstate(under="ignore"):
        return -np.logaddexp(0.0, -x), -np.logaddexp(0.0, x)


def _closed_form(f: Flux) -> TypeGuard[CubicFlux]:
    """True for the cubic where (3.14)–(3.15) hold to full precision."""
    return isinstance(f, CubicFlux) and (f.gamma < 1.0 - 1e-3 or f.gamma == 1.0)


def G_integral(x: ArrayLike, kappa: float | None = None, flux: Flux | None = None) -> FloatArray:
    """G = ∫ dφ/F(φ) at φ = 1/(1+e^{−x}) (the logit x keeps both ends resolved).

    Cubic (3.14), quadratic (3.15); the constant is that of (3.14).  Any other flux (or
    |1−κ| < 1e-3, where (3.14) loses digits) by quadrature of σ(1−σ)/F(σ) in x from x = 0.
    """
    f = _flux(kappa, flux)
    x = np.asarray(x, dtype=float)
    with np.errstate(under="ignore"):
        return _G_eval(f, x)


def _G_eval(f: Flux, x: FloatArray) -> FloatArray:
    if _closed_form(f):
        k, A = f.gamma, f.A
        lp, lq = _log_sigmoid(x)
        if k == 1.0:  # (3.14), κ = 1 (printed "ẑ = 1", ERRATA 4)
            with np.errstate(over="ignore"):
                return (lp - lq + 1.0 + np.exp(np.minimum(x, 700.0))) / A
        with np.errstate(under="ignore"):
            phi = np.exp(lp)
            l1k = np.log1p(-k * phi)
        return ((1.0 - k) * lp + k * l1k - lq) / (A * (1.0 - k))  # (3.14), κ ≠ 1
    return _G_general(f, x)


_TABLES: dict[tuple, CubicHermiteSpline] = {}


def _rate(f: Flux, x: FloatArray) -> FloatArray:
    """dG/dx = σ(1−σ)/F(σ), finite at both ends (→ 1/F′(0) and 1/(−F′(1)))."""
    lp, lq = _log_sigmoid(np.asarray(x, dtype=float))
    return np.exp(lp + lq) / f.F(np.exp(lp))


def _G_table(f: Flux) -> CubicHermiteSpline:
    """G(x) tabulated on x ∈ [−30, 30] by 8-point Gauss–Legendre quadrature per cell.

    (Fixed-node quadrature, not an adaptive ODE solver: near |x| = 30 a user's F(φ) is only
    as accurate as 1 − φ can be resolved, and an adaptive step control stalls on that noise.)
    """
    key = f.key()
    if key in _TABLES:
        return _TABLES[key]
    L = 30.0  # φ = σ(±30) is still resolved in double precision
    x = np.linspace(-L, L, 24001)
    gx, gw = np.polynomial.legendre.leggauss(8)
    h = x[1] - x[0]
    nodes = x[:-1, None] + 0.5 * h * (gx[None, :] + 1.0)
    cells = 0.5 * h * np.sum(_rate(f, nodes) * gw[None, :], axis=1)
    g = np.concatenate([[0.0], np.cumsum(cells)])
    g -= g[x.size // 2]  # G(x = 0) = 0
    tab = CubicHermiteSpline(x, g, _rate(f, x))
    _TABLES[key] = tab
    return tab


def _G_general(f: Flux, x: FloatArray) -> FloatArray:
    tab = _G_table(f)
    L = float(tab.x[-1])
    xc = np.clip(x, -L, L)
    val = tab(xc)
    r_hi, r_lo = float(_rate(f, np.array(L))), float(_rate(f, np.array(-L)))
    return np.where(x > L, val + r_hi * (x - L), np.where(x < -L, val + r_lo * (x + L), val))


class SteadyProfile:
    """The steady profile φ(ẑ) of (3.12) with ∫₀¹ φ dẑ = Φ; callable, plus ``C``."""

    def __init__(self, f: Flux, Phi: float, lam: float, C: float) -> None:
        self.flux, self.Phi, self.lam, self.C = f, Phi, lam, C

    def logit(self, z: ArrayLike) -> FloatArray:
        """x(ẑ) with φ = σ(x): the root of C − λ G(x) = ẑ (G increasing in x)."""
        z = np.asarray(z, dtype=float)
        target = (self.C - z) / self.lam
        f = self.flux
        if not _closed_form(f):  # monotone table: interpolate, then polish by Newton
            tab = _G_table(f)
            gx = tab(tab.x)
            x = np.interp(target, gx, tab.x)
            lo_r, hi_r = float(_rate(f, tab.x[:1])[0]), float(_rate(f, tab.x[-1:])[0])
            x = np.where(target < gx[0], tab.x[0] + (target - gx[0]) / lo_r, x)
            x = np.where(target > gx[-1], tab.x[-1] + (target - gx[-1]) / hi_r, x)
            L = float(tab.x[-1])
            for _ in range(3):
                x = x - (G_integral(x, flux=f) - target) / _rate(f, np.clip(x, -L, L))
            return x
        lo = np.full_like(z, -1.0)
        hi = np.full_like(z, 1.0)
        for _ in range(48):  # expand the bracket geometrically
            lo = np.where(G_integral(lo, flux=f) > target, lo * 2.0, lo)
            hi = np.where(G_integral(hi, flux=f) < target, hi * 2.0, hi)
        return vbisect(lambda x: G_integral(x, flux=f) - target, lo, hi, xtol=1e-14)

    def __call__(self, z: ArrayLike) -> FloatArray:
        x = self.logit(z)
        with np.errstate(under="ignore"):
            return np.exp(_log_sigmoid(x)[0])


def _mass(f: Flux, lam: float, C: float) -> float:
    """I(C) = ∫₀¹ ẑ_e dφ (3.17)–(3.18), written in the logit x with dφ = σ(1−σ) dx."""
    prof = SteadyProfile(f, 0.0, lam, C)
    x1, x0 = (float(v) for v in prof.logit(np.array([0.0, 1.0])))  # ẑ = 0 at x1, ẑ = 1 at x0

    def integrand(x: float) -> float:
        lp, lq = _log_sigmoid(np.array(x))
        z = C - lam * float(G_integral(np.array(x), flux=f))
        with np.errstate(under="ignore"):
            return min(max(z, 0.0), 1.0) * float(np.exp(lp + lq))

    # dφ = σ(1−σ) dx is concentrated in |x| ≲ 40 while ẑ_e varies over |x| ~ 1/λ: split there
    cuts = sorted({x0, x1, *[c for c in (-40.0, -10.0, 0.0, 10.0, 40.0) if x0 < c < x1]})
    val = sum(
        integrate.quad(integrand, a, b, epsabs=1e-15, epsrel=1e-13, limit=400)[0]
        for a, b in zip(cuts[:-1], cuts[1:], strict=True)
    )
    with np.errstate(under="ignore"):
        phi0 = float(np.exp(_log_sigmoid(np.array(x0))[0]))
    return phi0 + val  # ẑ_e = 1 for φ < φ(ẑ = 1)


def steady_profile(
    Phi: float,
    Sr: float,
    Dr: float,
    kappa: float | None = None,
    flux: Flux | None = None,
    n: int = 201,
) -> tuple[FloatArray, FloatArray, SteadyProfile]:
    """The steady segregation–remixing profile (3.12) with the integral constraint (3.16).

    Returns (ẑ[n], φ[n], profile) with ẑ evenly spaced on [0, 1].  Φ = 0 and 1 give the
    uniform states.
    """
    f = _flux(kappa, flux)
    P = float(_check_Phi(Phi))
    Sr = _positive("Sr", Sr)
    Dr = _positive("Dr", Dr)
    if int(n) != n or n < 2:
        raise ValueError(f"n must be an integer >= 2, got {n!r}")
    z = np.linspace(0.0, 1.0, int(n))
    lam = Dr / Sr
    if not lam >= 1e-12:  # below, the profile is the sharp interface to rounding
        raise ValueError(
            f"Dr must be >= 1e-12 Sr for the steady profile (3.12), got Dr = {Dr:g}, Sr = {Sr:g}"
        )
    if P in (0.0, 1.0):
        prof = SteadyProfile(f, P, lam, math.nan)
        return z, np.full_like(z, P), prof
    # I(C) increases from 0 to 1; bracket C around the sharp-interface guess C ≈ Φ + λG(x=0)
    c0 = P

    def resid(C: float) -> float:
        return _mass(f, lam, C) - P

    lo, hi = c0 - 1.0, c0 + 1.0
    for _ in range(60):
        if resid(lo) < 0:
            break
        lo -= 2.0 * (c0 - lo)
    for _ in range(60):
        if resid(hi) > 0:
            break
        hi += 2.0 * (hi - c0)
    C = float(optimize.brentq(resid, lo, hi, xtol=1e-14, rtol=1e-14))
    prof = SteadyProfile(f, P, lam, C)
    return z, prof(z), prof
