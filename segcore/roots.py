"""A vectorised bracketed root finder: regula falsi with the Anderson–Björck weighting.

Used to invert the implicit characteristic families of the non-centred fan EAFE (2.27) and
the compression wave FGAF (2.30) of Gajjar et al. (2016), J. Fluid Mech. 794 (part 4), and
the implicit particle paths of §3.  Regula falsi with the Anderson–Björck weighting of the
retained end (the Illinois halving where that factor is not positive) converges
superlinearly: a lens-tail raster needs ~6 evaluations per point instead of ~7.5 with the
plain Illinois halving (and ~45 with bisection).

The inflow problems use :func:`segcore.flux.vbisect` (bisection, then one secant step):
routed to this solver, the graded inflow at ψ_A = 1e-9 gave ξ_F ≈ 1.05e6 instead of 1.54,
so the two are not merged yet.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ._typing import FloatArray

__all__ = ["anderson_bjorck"]


def anderson_bjorck(
    g: Callable[[FloatArray, NDArray[np.intp]], FloatArray],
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
    for _ in range(maxiter):
        if act.size == 0:
            break
        d = fb - fa
        ok = d != 0.0
        x = b - fb * (b - a) / np.where(ok, d, 1.0)
        # outside the bracket (or no secant): bisect
        bad = ~ok | ((x - a) * (x - b) >= 0.0)
        if bad.any():
            x[bad] = 0.5 * (a[bad] + b[bad])
        fx = np.asarray(g(x, act), dtype=float)
        same = (fx > 0) == (fb > 0)
        # Anderson–Björck: when the end a is retained, scale f(a) by 1 − f(x)/f(b)
        # (by ½ if that is not positive) — the Illinois idea with a better factor
        m = 1.0 - fx / np.where(fb != 0.0, fb, 1.0)
        fa = np.where(same, fa * np.where(m > 0.0, m, 0.5), fb)
        a = np.where(same, a, b)
        step = np.abs(x - b)
        b, fb = x, fx
        done = (np.abs(fb) <= ftol) | (step <= xtol) | (np.abs(b - a) <= xtol)
        if done.any():
            out[act[done]] = b[done]
            keep = ~done
            act, a, b, fa, fb = act[keep], a[keep], b[keep], fa[keep], fb[keep]
    if act.size:  # iteration cap: the last iterate
        out[act] = b
    return out.reshape(shape)
