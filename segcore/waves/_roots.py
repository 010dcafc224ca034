"""A vectorised bracketed root solver (Illinois regula falsi) for the wave solutions.

Used to invert the implicit characteristic families of the non-centred fan EAFE (2.27) and
the compression wave FGAF (2.30) of Gajjar et al. (2016), J. Fluid Mech. 794 (part 4), and
the implicit particle paths of §3.  Converges superlinearly, so a raster needs about a
quarter of the function evaluations of plain bisection.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["illinois"]

FloatArray = NDArray[np.float64]


def illinois(
    g: Callable[[FloatArray], FloatArray],
    lo: FloatArray,
    hi: FloatArray,
    *,
    glo: FloatArray | None = None,
    ghi: FloatArray | None = None,
    xtol: float = 1e-14,
    maxiter: int = 60,
) -> FloatArray:
    """Roots of ``g`` bracketed element-wise by [lo, hi] (g(lo) g(hi) ≤ 0 assumed).

    Parameters
    ----------
    g : callable
        Vectorised; called on arrays of the bracket's shape.
    lo, hi : ndarray
        Brackets.
    glo, ghi : ndarray, optional
        g at the brackets when already known.
    xtol : float
        Absolute tolerance on the root.
    """
    a = np.array(lo, dtype=float, copy=True)
    b = np.array(hi, dtype=float, copy=True)
    fa = np.asarray(g(a) if glo is None else glo, dtype=float).copy()
    fb = np.asarray(g(b) if ghi is None else ghi, dtype=float).copy()
    side = np.zeros(a.shape, dtype=np.int8)
    x = 0.5 * (a + b)
    for _ in range(maxiter):
        d = fb - fa
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(d != 0.0, b - fb * (b - a) / np.where(d != 0.0, d, 1.0), 0.5 * (a + b))
        bad = ~np.isfinite(x) | (x <= np.minimum(a, b)) | (x >= np.maximum(a, b))
        x = np.where(bad, 0.5 * (a + b), x)
        fx = np.asarray(g(x), dtype=float)
        same_b = np.sign(fx) == np.sign(fb)
        # root between a and x: move b to x (and halve fa if b moved twice: Illinois)
        a_new = np.where(same_b, a, b)
        fa_new = np.where(same_b, np.where(side == 1, 0.5 * fa, fa), fb)
        side = np.where(same_b, 1, -1).astype(np.int8)
        a, fa = a_new, fa_new
        b, fb = x, fx
        if np.all((np.abs(b - a) <= xtol) | (fx == 0.0)):
            break
    return b
