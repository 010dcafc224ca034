"""Reference (exact) data for the finite-volume problems: cell averages and L1 errors.

- inflow problems: the exact solutions of part 2 §5–6 (:mod:`segcore.inflow`), averaged over
  the cells by composite Gauss–Legendre quadrature on sub-cells (discontinuities then cost at
  most a sub-cell's share of the jump);
- the shear box with D_r = 0: the same equation as normally graded inflow with ξ = t̂/H,
  ψ = ẑ/H and ψ_A = 1 − Φ ((3.6) of part 3 against (4.3) of part 2);
- the shear-box steady state (3.12)–(3.18) of part 3: the closed form (3.14)/(3.15) of
  ẑ(φ) for the cubic and the quadratic, inverted by bracketing, with the constant C fixed by
  the mass constraint (3.16) through the extended solution (3.17)–(3.18).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import integrate, optimize

from .._typing import FloatArray
from ..flux import CubicFlux, Flux, vbisect

__all__ = ["cell_mean", "l1_error", "steady_z_of_phi", "steady_profile_cells"]


def cell_mean(
    fn: Callable[[FloatArray], FloatArray], n: int, lo: float, hi: float, sub: int = 16
) -> FloatArray:
    """Averages of fn over ``n`` equal cells of [lo, hi] (4-point Gauss on ``sub`` sub-cells)."""
    x, w = np.polynomial.legendre.leggauss(4)
    m = n * sub
    h = (hi - lo) / m
    pts = lo + h * (np.arange(m)[:, None] + 0.5 * (x[None, :] + 1.0))
    vals = np.asarray(fn(pts), dtype=float)
    return (vals @ w * 0.5).reshape(n, sub).mean(axis=1)


def l1_error(phi: FloatArray, ref: FloatArray, length: float = 1.0) -> float:
    """Discrete L1 norm ∑|φ − φ_ref| Δ over cells of total length ``length``."""
    return float(np.sum(np.abs(np.asarray(phi) - np.asarray(ref))) * length / np.size(phi))


def steady_z_of_phi(flux: Flux, Sr: float, Dr: float) -> Callable[[FloatArray], FloatArray]:
    """ẑ(φ) − C of the steady profile (3.13): −(D_r/S_r) ∫ dφ/F, zero at φ = 1/2.

    The cubic uses (3.14) (with its κ = 1 case, erratum 4) and the quadratic (3.15);
    any other flux integrates 1/F numerically.
    """
    k = Dr / Sr
    if isinstance(flux, CubicFlux):
        A, g = flux.A, flux.gamma
        if g < 1.0:

            def G(p: FloatArray) -> FloatArray:  # (3.14), κ ≠ 1; (3.15) at κ = 0
                return np.log(p ** (1.0 - g) * (1.0 - g * p) ** g / (1.0 - p)) / (A * (1.0 - g))
        else:

            def G(p: FloatArray) -> FloatArray:  # (3.14), κ = 1
                return (np.log(p / (1.0 - p)) + 1.0 / (1.0 - p)) / A

        G0 = float(G(np.array(0.5)))
        return lambda p: -k * (G(np.asarray(p, dtype=float)) - G0)

    def Gnum(p: FloatArray) -> FloatArray:
        p = np.asarray(p, dtype=float)
        flat = p.ravel()
        out = np.array([integrate.quad(lambda s: 1.0 / float(flux.F(s)), 0.5, v)[0] for v in flat])
        return -k * out.reshape(p.shape)

    return Gnum


def steady_profile_cells(
    flux: Flux, Sr: float, Dr: float, Phi: float, H: float, n: int
) -> FloatArray:
    """Cell averages on ``n`` cells of [0, H] of the steady profile with ∫φ dẑ = Φ H.

    φ(ẑ) is the inverse of ẑ = C + g(φ) (:func:`steady_z_of_phi`); C solves the mass
    constraint (3.18), ∫₀¹ ẑ_e dφ = Φ H with ẑ_e = max(0, min(H, ẑ)) (3.17).
    """
    if Phi <= 0.0 or Phi >= 1.0:
        return np.full(n, float(Phi))
    g = steady_z_of_phi(flux, Sr, Dr)
    eps = 1e-15
    # Gauss–Legendre in φ on a graded grid (log-clustered at both ends, where g is singular)
    u = np.linspace(-36.0, 36.0, 1201)
    pg = 1.0 / (1.0 + np.exp(-u))
    x, w = np.polynomial.legendre.leggauss(8)
    a, b = pg[:-1, None], pg[1:, None]
    pq = (a + 0.5 * (b - a) * (x + 1.0)).ravel()
    wq = (0.5 * (b - a) * w).ravel()
    gq = g(np.clip(pq, eps, 1 - eps))

    def mass(C: float) -> float:  # (3.18)
        return float(np.sum(np.clip(C + gq, 0.0, H) * wq)) - Phi * H

    lo, hi = -10.0 * H - 50.0 * Dr / Sr, 10.0 * H + 50.0 * Dr / Sr
    C = optimize.brentq(mass, lo, hi, xtol=1e-15)

    def phi_of_z(z: FloatArray) -> FloatArray:
        z = np.asarray(z, dtype=float)
        # g decreases in φ: solve C + g(φ) = z on [eps, 1 − eps]
        lo_ = np.full(z.shape, eps)
        hi_ = np.full(z.shape, 1.0 - eps)
        sol = vbisect(lambda p: C + g(p) - z, lo_, hi_, xtol=1e-15)
        top, bot = C + float(g(np.array(eps))), C + float(g(np.array(1.0 - eps)))
        return np.where(z >= top, 0.0, np.where(z <= bot, 1.0, sol))

    return cell_mean(phi_of_z, n, 0.0, H, sub=4)
