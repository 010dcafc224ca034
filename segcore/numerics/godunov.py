"""The exact Godunov flux (Osher's form) for the segregation flux, and a first-order march.

For φ_ξ + f(φ)_ψ = 0 with f = −S_r F (part 2, (4.3)), the Godunov flux is
min_{[u_l, u_r]} f if u_l ≤ u_r, else max_{[u_r, u_l]} f (Osher 1984).  It is entropy-correct for
non-convex F.  The extrema are taken over the interval ends and the interior critical points
of F, so the cubic and the quadratic need no sampling.  Ghost states φ = 1 below (ψ = 0) and
φ = 0 above (ψ = 1) give exactly zero flux through the walls (F(0) = F(1) = 0).

:class:`GodunovKernel` is the precomputed, allocation-light form used by the high-order
schemes: it caches the critical values of F and the inflexion point, and also returns the
local wave-speed bound max |f′| over the hull of a Riemann problem for the adaptive step.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._typing import FloatArray
from ..flux import CubicFlux, Flux

__all__ = ["godunov_flux", "march_xi_first_order", "cell_averages", "GodunovKernel"]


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


class GodunovKernel:
    """Precomputed exact Godunov flux and wave-speed bound for f = −S_r F.

    Parameters
    ----------
    flux : Flux
        Any member of the class; the closed-form members supply their critical points and
        inflexion point exactly, the others through the numerical fallbacks of :class:`Flux`.
    Sr : float
        Segregation number S_r > 0.

    Notes
    -----
    F has a single interior maximum and no interior minimum in the class of part 2 §3, so the
    minimum of F over an interval is attained at an end; the maximum may be at an interior
    critical point.  F′ is monotone on either side of the inflexion point, so
    max |F′| over [a, b] is attained at a, b or φ_inf.
    """

    def __init__(self, flux: Flux, Sr: float) -> None:
        self.flux = flux
        self.Sr = float(Sr)
        self.F: Callable[[FloatArray], FloatArray] = flux.F
        self.dF: Callable[[FloatArray], FloatArray] = flux.dF
        self.crit = tuple(float(c) for c in flux.critical_points)
        self.Fcrit = tuple(float(flux.F(np.array(c))) for c in self.crit)
        pi = flux.phi_inf
        self.phi_inf = None if pi is None or not (0.0 < pi < 1.0) else float(pi)
        self.dF_inf = None if self.phi_inf is None else abs(float(flux.dF(np.array(self.phi_inf))))
        self.max_speed = self.Sr * float(flux.max_abs_dF)
        # S_r F = (S_r A) p (1 − p)(1 − γp) for the cubic (3.4) and the quadratic (2.14),
        # in factored form so that F(0) = F(1) = 0 exactly (zero wall fluxes)
        if isinstance(flux, CubicFlux):
            self._cubic: tuple[float, float] | None = (self.Sr * flux.A, flux.gamma)
        else:
            self._cubic = None

    def _srF(self, p: FloatArray) -> FloatArray:
        """S_r F(p) into a new array (in place arithmetic for the cubic)."""
        if self._cubic is None:
            return self.Sr * self.F(p)
        k, g = self._cubic
        t = 1.0 - p
        t *= p
        if g != 0.0:
            u = p * (-g)
            u += 1.0
            t *= u
        t *= k
        return t

    def __call__(self, ul: FloatArray, ur: FloatArray) -> FloatArray:
        """Godunov flux G(ul, ur) of f = −S_r F (ul below, ur above the face)."""
        if len(self.crit) == 1:
            # f = −S_r F has a single minimum at c = φ_max, so min over [ul, ur] (ul ≤ ur)
            # and max over [ur, ul] (ul > ur) are both max(f(max(ul, c)), f(min(ur, c))).
            c = self.crit[0]
            w = np.empty((2,) + np.shape(ul))  # both arguments in one evaluation of F
            np.maximum(ul, c, out=w[0])
            np.minimum(ur, c, out=w[1])
            Fw = self._srF(w)
            G = np.minimum(Fw[0], Fw[1])
            np.negative(G, out=G)
            return G
        return godunov_flux(self.flux, self.Sr, ul, ur)

    def speed(self, ext: FloatArray) -> float:
        """S_r max |F′| over the hulls of the neighbour pairs (ext[i], ext[i+1]) along axis 0."""
        s = float(np.max(np.abs(self.dF(ext))))
        pinf, dF_inf = self.phi_inf, self.dF_inf  # both None together (a convex flux)
        if pinf is not None and dF_inf is not None and s < dF_inf:
            below = ext <= pinf
            if np.any(below[:-1] != below[1:]):  # some pair straddles φ_inf
                s = dF_inf
        return self.Sr * s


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
    kern = GodunovKernel(flux, Sr)
    while xi < xi_end - 1e-14:
        dxi = min(dxi_max, xi_end - xi)
        ext[1:-1] = phi
        G = kern(ext[:-1], ext[1:])
        G[0] = G[-1] = 0.0  # (2.21), part 2: no flux through ψ = 0, 1 (exact zero already)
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
