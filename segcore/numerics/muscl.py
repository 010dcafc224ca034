"""MUSCL reconstruction with TVD limiters and the conservative segregation operator.

Semi-discrete finite-volume form of the segregation term of part 2 (2.18),
∂φ/∂t + ∂(−S_r F(φ))/∂z = 0, on N equal cells between two impermeable walls.
Face states come from a piecewise-linear (MUSCL, van Leer 1979) reconstruction with a TVD
slope limiter; the face flux is the exact Godunov flux (:class:`GodunovKernel`).  The wall
fluxes are exactly zero (the no-flux condition (2.21), part 2), so the operator is
conservative to round-off: its entries sum to zero up to the telescoping of the face fluxes.

The reconstruction uses the ghost states φ = 1 below and φ = 0 above (the pure phases that
collect at the walls); they enter only through the limited slopes of the wall cells.

With a TVD limiter (slope bounded by twice the one-sided differences) a forward-Euler step
keeps every cell inside the range of its neighbours for CFL ≤ 1/2, so the SSP Runge–Kutta
schemes of :mod:`segcore.numerics.timestep` preserve 0 ≤ φ ≤ 1 at that CFL number.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._typing import FloatArray
from .godunov import GodunovKernel

__all__ = ["LIMITERS", "limited_slopes", "SegregationOperator"]


def _minmod(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.where(a * b > 0.0, np.where(np.abs(a) < np.abs(b), a, b), 0.0)


def _vanleer(a: FloatArray, b: FloatArray) -> FloatArray:
    # 2ab/(a + b) where ab > 0, else 0, written without branches
    aa = np.abs(a)
    ab = np.abs(b)
    num = a * ab
    num += aa * b
    den = aa + ab
    den += 1e-300
    return num / den


def _mc(a: FloatArray, b: FloatArray) -> FloatArray:
    s = np.minimum(np.minimum(2.0 * np.abs(a), 2.0 * np.abs(b)), 0.5 * np.abs(a + b))
    return np.where(a * b > 0.0, np.sign(a) * s, 0.0)


def _superbee(a: FloatArray, b: FloatArray) -> FloatArray:
    s1 = _minmod(2.0 * a, b)
    s2 = _minmod(a, 2.0 * b)
    return np.where(np.abs(s1) > np.abs(s2), s1, s2)


def _none(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.zeros_like(a)


#: TVD slope limiters σ(Δ₋, Δ₊); ``"none"`` gives the first-order Godunov scheme.
LIMITERS: dict[str, Callable[[FloatArray, FloatArray], FloatArray]] = {
    "none": _none,
    "minmod": _minmod,
    "vanleer": _vanleer,
    "mc": _mc,
    "superbee": _superbee,
}


def limited_slopes(ext: FloatArray, limiter: str) -> FloatArray:
    """Limited slopes (per cell, in units of one cell) of the interior of ``ext`` along axis 0.

    ``ext`` holds one ghost cell at each end of axis 0.
    """
    d = ext[1:] - ext[:-1]
    return LIMITERS[limiter](d[:-1], d[1:])


class SegregationOperator:
    """L(φ) = −(G_{i+½} − G_{i−½})/Δz for the flux −S_r F on N cells between walls.

    Parameters
    ----------
    kernel : GodunovKernel
        The exact Godunov flux for −S_r F.
    n : int
        Number of cells along axis 0 (the vertical ψ or z direction).
    dz : float
        Cell size.
    limiter : str
        One of :data:`LIMITERS`.
    ghost : tuple of float
        Ghost states (below, above) for the reconstruction, default (1, 0).
    """

    def __init__(
        self,
        kernel: GodunovKernel,
        n: int,
        dz: float,
        limiter: str = "vanleer",
        ghost: tuple[float, float] = (1.0, 0.0),
    ) -> None:
        if limiter not in LIMITERS:
            raise ValueError(f"limiter must be one of {', '.join(LIMITERS)}, got {limiter!r}")
        self.kernel = kernel
        self.n = int(n)
        self.dz = float(dz)
        self.limiter = limiter
        self.ghost = ghost

    def _extend(self, phi: FloatArray) -> FloatArray:
        shape = (phi.shape[0] + 2,) + phi.shape[1:]
        ext = np.empty(shape)
        ext[0] = self.ghost[0]
        ext[-1] = self.ghost[1]
        ext[1:-1] = phi
        return ext

    def interior_fluxes(self, phi: FloatArray) -> FloatArray:
        """The N − 1 interior face fluxes G_{i+½}, i = 0 … N − 2 (the wall fluxes are zero)."""
        if self.limiter == "none":
            return self.kernel(phi[:-1], phi[1:])
        s = limited_slopes(self._extend(phi), self.limiter)
        s *= 0.5
        ul = phi[:-1] + s[:-1]
        ur = phi[1:] - s[1:]
        return self.kernel(ul, ur)

    def hancock_fluxes(self, phi: FloatArray, dt: float) -> FloatArray:
        """Interior face fluxes of the one-step MUSCL–Hancock scheme (van Leer 1984; Toro §14.4).

        The limited face values φ_i ∓ σ_i/2 are evolved by half a step with the cell's own
        flux difference, φ̄ = φ − (Δt/2Δz)(f(φ_i + σ_i/2) − f(φ_i − σ_i/2)), clipped to [0, 1]
        (which keeps the fluxes single valued, so conservation is untouched), and the exact
        Godunov flux is taken between the evolved states.
        """
        s = limited_slopes(self._extend(phi), self.limiter)
        s *= 0.5
        b = np.empty((2,) + phi.shape)  # b[0] = φ − σ/2 (lower face), b[1] = φ + σ/2 (upper)
        np.subtract(phi, s, out=b[0])
        np.add(phi, s, out=b[1])
        k = self.kernel
        Fb = k._srF(b)
        df = Fb[0] - Fb[1]  # f(hi) − f(lo) with f = −S_r F
        df *= 0.5 * dt / self.dz
        b -= df
        np.clip(b, 0.0, 1.0, out=b)
        return k(b[1, :-1], b[0, 1:])

    def hancock_increment(self, phi: FloatArray, dt: float) -> FloatArray:
        """Δφ of one MUSCL–Hancock step (zero wall fluxes)."""
        G = self.hancock_fluxes(phi, dt)
        out = np.empty_like(phi)
        out[0] = -G[0]
        np.subtract(G[:-1], G[1:], out=out[1:-1])
        out[-1] = G[-1]
        out *= dt / self.dz
        return out

    def face_fluxes(self, phi: FloatArray) -> FloatArray:
        """The N + 1 face fluxes G (walls included, exactly zero there)."""
        G = np.zeros((phi.shape[0] + 1,) + phi.shape[1:])
        with np.errstate(under="ignore"):
            G[1:-1] = self.interior_fluxes(phi)
        return G

    def __call__(self, phi: FloatArray) -> FloatArray:
        """L(φ).  Tiny slopes may underflow gradually; callers run it under
        ``np.errstate(under="ignore")`` (the solvers' step loops do)."""
        G = self.interior_fluxes(phi)
        out = np.empty_like(phi)
        out[0] = -G[0]  # zero flux through the base, (2.21) part 2
        np.subtract(G[:-1], G[1:], out=out[1:-1])
        out[-1] = G[-1]  # zero flux through the surface
        out *= 1.0 / self.dz
        return out

    def max_speed(self, phi: FloatArray) -> float:
        """Local bound S_r max |F′| over every face hull (ghost states included)."""
        return self.kernel.speed(self._extend(phi))
