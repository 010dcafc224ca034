"""Implicit diffusion with no-flux walls for the segregation–remixing equation.

The remixing term ∂/∂z(D_r ∂φ/∂z) of part 3 (3.2) and part 4 (1.1), discretised on N equal
cells with zero diffusive flux through both walls (the diffusive half of the no-flux
condition (3.3), part 3; the segregation operator supplies a zero segregation flux there, so
the total wall flux vanishes).  D is symmetric tridiagonal with zero column sums, so
(I − Δt D)⁻¹ conserves ∑φ, is an M-matrix inverse (bounds preserved), and is solved with
a banded LAPACK solve for any number of columns at once (the 2D solver's x columns).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_banded

from .._typing import FloatArray

__all__ = ["Diffusion"]


class Diffusion:
    """The operator D φ = D_r φ_zz (no-flux walls) on ``n`` cells of size ``dz``.

    Parameters
    ----------
    Dr : float
        Diffusive remixing coefficient D_r ≥ 0.
    n : int
        Number of cells along axis 0.
    dz : float
        Cell size.
    """

    def __init__(self, Dr: float, n: int, dz: float) -> None:
        self.Dr = float(Dr)
        self.n = int(n)
        self.dz = float(dz)
        self._ab: dict[float, FloatArray] = {}
        self._inv: dict[float, FloatArray] = {}

    def apply(self, phi: FloatArray) -> FloatArray:
        """D φ along axis 0 (face fluxes D_r Δφ/Δz, zero at the walls)."""
        q = np.zeros((phi.shape[0] + 1,) + phi.shape[1:])
        np.subtract(phi[1:], phi[:-1], out=q[1:-1])
        q *= self.Dr / (self.dz * self.dz)
        return q[1:] - q[:-1]

    def _banded(self, dt: float) -> FloatArray:
        ab = self._ab.get(dt)
        if ab is None:
            r = dt * self.Dr / (self.dz * self.dz)
            ab = np.zeros((3, self.n))
            ab[0, 1:] = -r
            ab[2, :-1] = -r
            ab[1, :] = 1.0 + 2.0 * r
            ab[1, 0] = ab[1, -1] = 1.0 + r  # no-flux walls
            if len(self._ab) > 8:
                self._ab.clear()
            self._ab[dt] = ab
        return ab

    def solve(self, rhs: FloatArray, dt: float) -> FloatArray:
        """(I − Δt D)⁻¹ rhs along axis 0.

        Small systems (N ≤ 64) use a cached explicit inverse: the banded LAPACK call costs
        more than the product there, and the step size repeats (CFL-limited steps).
        """
        if self.n <= 64:
            inv = self._inv.get(dt)
            if inv is None:
                if len(self._inv) > 8:
                    self._inv.clear()
                ab = self._banded(dt)
                M = np.diag(ab[1]) + np.diag(ab[0, 1:], 1) + np.diag(ab[2, :-1], -1)
                inv = self._inv[dt] = np.linalg.inv(M)
            return inv @ rhs
        return solve_banded((1, 1), self._banded(dt), rhs, check_finite=False)
