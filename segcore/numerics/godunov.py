"""The exact Godunov flux (Osher's form) for the segregation flux, and a first-order march.

For φ_ξ + f(φ)_ψ = 0 with f = −S_r F (part 2, (4.3)), the Godunov flux is
min_{[u_l, u_r]} f if u_l ≤ u_r, else max_{[u_r, u_l]} f (Osher 1984).  It is entropy-correct for
non-convex F.  The extrema are taken over the interval ends and the interior critical points
of F, so the cubic and the quadratic need no sampling.  Ghost states φ = 1 below (ψ = 0) and
φ = 0 above (ψ = 1) give exactly zero flux through the walls (F(0) = F(1) = 0).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..flux import Flux

__all__ = ["godunov_flux", "march_xi_first_order", "cell_averages"]

FloatArray = NDArray[np.float64]


def godunov_flux(flux: Flux, Sr: float, ul: FloatArray, ur: FloatArray) -> FloatArray:
    """Exact Godunov flux of f = −S_r F between states ``ul`` (below) and ``ur`` (above)."""
    ul = np.asarray(ul, dtype=float)
    ur = np.asarray(ur, dtype=float)
    lo = np.minimum(ul, ur)
    hi = np.maximum(ul, ur)
    Fl, Fr = flux.F(ul), flux.F(ur)
    Fmax = np.maximum(Fl, Fr)
    Fmin = np.minimum(Fl, Fr)
    for c in flux.critical_points:
        inside = (lo <= c) & (c <= hi)
        Fc = float(flux.F(c))
        Fmax = np.where(inside, np.maximum(Fmax, Fc), Fmax)
        Fmin = np.where(inside, np.minimum(Fmin, Fc), Fmin)
    # ul ≤ ur: min f = −S_r max F ; ul > ur: max f = −S_r min F
    return np.where(ul <= ur, -Sr * Fmax, -Sr * Fmin)


def march_xi_first_order(
    flux: Flux, Sr: float, phi0: FloatArray, xi_end: float, cfl: float = 0.9
) -> tuple[FloatArray, int]:
    """March cell averages ``phi0`` on N equal cells of ψ ∈ [0, 1] from ξ = 0 to ``xi_end``.

    First-order Godunov with forward Euler in ξ.  Returns (φ, steps).
    """
    phi = np.array(phi0, dtype=float, copy=True)
    n = phi.size
    dpsi = 1.0 / n
    smax = Sr * flux.max_abs_dF
    dxi_max = cfl * dpsi / smax
    xi = 0.0
    steps = 0
    ext = np.empty(n + 2)
    ext[0], ext[-1] = 1.0, 0.0  # ghost states: pure small below, pure large above
    while xi < xi_end - 1e-14:
        dxi = min(dxi_max, xi_end - xi)
        ext[1:-1] = phi
        G = godunov_flux(flux, Sr, ext[:-1], ext[1:])
        phi -= (dxi / dpsi) * (G[1:] - G[:-1])
        xi += dxi
        steps += 1
    return phi, steps


def cell_averages(fn, n: int, order: int = 8, lo: float = 0.0, hi: float = 1.0) -> FloatArray:
    """Cell averages of a vectorised fn(ψ) on ``n`` equal cells by Gauss–Legendre quadrature."""
    x, w = np.polynomial.legendre.leggauss(order)
    edges = np.linspace(lo, hi, n + 1)
    h = edges[1] - edges[0]
    pts = edges[:-1, None] + 0.5 * h * (x[None, :] + 1.0)
    return np.sum(fn(pts) * w[None, :], axis=1) * 0.5
