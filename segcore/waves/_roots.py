"""A vectorised bracketed root solver (Illinois regula falsi) for the wave solutions.

Used to invert the implicit characteristic families of the non-centred fan EAFE (2.27) and
the compression wave FGAF (2.30) of Gajjar et al. (2016), J. Fluid Mech. 794 (part 4), and
the implicit particle paths of §3.  Converges superlinearly, so a raster needs about a
third of the function evaluations of plain bisection.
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
    xtol: float = 1e-13,
    maxiter: int = 80,
) -> FloatArray:
    """Roots of ``g`` bracketed element-wise by [lo, hi] (g(lo) g(hi) ≤ 0 assumed).

    Parameters
    ----------
    g : callable
        ``g(s, idx)``: residuals at trial roots ``s`` for the problems ``idx`` (indices into
        the flattened brackets); only unconverged problems are evaluated.
    lo, hi : ndarray
        Brackets.
    glo, ghi : ndarray, optional
        g at the brackets when already known.
    xtol : float
        Absolute tolerance on the root.
    maxiter : int
        Iteration cap (bisection fallback guarantees progress).
    """
    a = np.array(lo, dtype=float, copy=True).ravel()
    b = np.array(hi, dtype=float, copy=True).ravel()
    every = np.arange(a.size)
    fa = np.array(g(a, every) if glo is None else glo, dtype=float, copy=True).ravel()
    fb = np.array(g(b, every) if ghi is None else ghi, dtype=float, copy=True).ravel()
    shape = np.shape(lo)
    out = np.where(fa == 0.0, a, b)
    ftol = 1e-15 * max(1.0, float(np.max(np.abs(np.concatenate([fa, fb])), initial=0.0)))
    act = np.nonzero((fa != 0.0) & (fb != 0.0))[0]
    a, b, fa, fb = a[act], b[act], fa[act], fb[act]
    side = np.zeros(act.size, dtype=np.int8)
    for _ in range(maxiter):
        if act.size == 0:
            break
        d = fb - fa
        x = b - fb * (b - a) / np.where(d != 0.0, d, 1.0)
        bad = (d == 0.0) | ~((x > np.minimum(a, b)) & (x < np.maximum(a, b)))
        x[bad] = 0.5 * (a[bad] + b[bad])
        fx = np.asarray(g(x, act), dtype=float)
        same = (fx > 0) == (fb > 0)
        # Illinois: when the same end is retained twice running, halve its value
        fa = np.where(same & (side == 1), 0.5 * fa, fa)
        a = np.where(same, a, b)
        fa = np.where(same, fa, fb)
        side = np.where(same, 1, -1).astype(np.int8)
        step = np.abs(x - b)
        b, fb = x, fx
        out[act] = b
        done = (np.abs(fb) <= ftol) | (step <= xtol) | (np.abs(b - a) <= xtol)
        if np.any(done):
            keep = ~done
            act, a, b, fa, fb, side = act[keep], a[keep], b[keep], fa[keep], fb[keep], side[keep]
    return out.reshape(shape)
