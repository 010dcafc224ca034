"""The one vectorised bracketed root finder of segcore: regula falsi, Anderson–Björck.

Used to invert the implicit relations of the exact solutions (Gajjar & Gray 2014, part 2:
image points, fans and shocks; Gajjar et al. 2016, part 4: the characteristic families
(2.27), (2.30) and the particle paths of §3; the maps z(ψ) of (4.2)).

Each element keeps a bracket [a, b] with a sign change.  The next iterate is the secant
point of the bracket; when the same end is retained twice its residual is scaled by the
Anderson–Björck factor 1 − f(x)/f(b) (by ½, the Illinois factor, where that is not
positive), which restores superlinear convergence.  Where the secant point is undefined or
falls outside the bracket (an infinite residual, equal residuals) the iterate is the
midpoint, so the bracket always shrinks.  A smooth problem converges in about 6–10
evaluations per element instead of the ~50 of bisection to 1e-15.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["anderson_bjorck", "bracketed_root"]

FloatArray = NDArray[np.float64]


def anderson_bjorck(
    g: Callable[[FloatArray, NDArray[np.intp]], FloatArray],
    lo: ArrayLike,
    hi: ArrayLike,
    *,
    glo: ArrayLike | None = None,
    ghi: ArrayLike | None = None,
    xtol: float = 1e-13,
    maxiter: int = 80,
    ftol: float | None = None,
) -> FloatArray:
    """Roots of ``g`` bracketed element-wise by [lo, hi] (g(lo) g(hi) ≤ 0 assumed).

    Parameters
    ----------
    g : callable
        ``g(s, idx)``: residuals at trial roots ``s`` for the problems ``idx`` (indices into
        the flattened brackets); only unconverged problems are evaluated.
    lo, hi : array_like
        Brackets (same shape).
    glo, ghi : array_like, optional
        g at the brackets when already known.
    xtol : float
        Absolute tolerance on the root (the last step, or the bracket width).
    maxiter : int
        Iteration cap (the bisection fallback guarantees progress).
    ftol : float, optional
        Also stop where |g| ≤ ftol; default 1e-15 × the largest finite |g| at the brackets.
        ``0`` stops on ``xtol`` alone (full accuracy in the argument).

    Returns
    -------
    ndarray
        The roots, in the shape of ``lo``.
    """
    a = np.array(lo, dtype=float, copy=True).ravel()
    b = np.array(hi, dtype=float, copy=True).ravel()
    every = np.arange(a.size)
    fa = np.array(g(a, every) if glo is None else glo, dtype=float, copy=True).ravel()
    fb = np.array(g(b, every) if ghi is None else ghi, dtype=float, copy=True).ravel()
    shape = np.shape(lo)
    # a bracket without a sign change (rounding at an end: ψ(1) − 1 = −1e-16) gives the end
    # with the smaller residual; a zero residual gives its end
    out = np.where((fa == 0.0) | (np.abs(fa) < np.abs(fb)), a, b)
    ends = np.abs(np.concatenate([fa, fb]))
    if ftol is None:
        ftol = 1e-15 * max(1.0, float(np.max(ends[np.isfinite(ends)], initial=0.0)))
    act = np.nonzero((fa != 0.0) & (fb != 0.0) & ((fa > 0) != (fb > 0)))[0]
    a, b, fa, fb = a[act], b[act], fa[act], fb[act]
    for _ in range(maxiter):
        if act.size == 0:
            break
        d = fb - fa
        ok = (d != 0.0) & np.isfinite(d) & np.isfinite(fb)
        with np.errstate(invalid="ignore", over="ignore"):
            x = b - fb * (b - a) / np.where(ok, d, 1.0)
        # no secant, or outside the bracket: bisect
        bad = ~ok | ~np.isfinite(x) | ((x - a) * (x - b) >= 0.0)
        if bad.any():
            x[bad] = 0.5 * (a[bad] + b[bad])
        fx = np.asarray(g(x, act), dtype=float)
        same = (fx > 0) == (fb > 0)
        # Anderson–Björck: when the end a is retained, scale f(a) by 1 − f(x)/f(b)
        # (by ½ if that is not positive) — the Illinois idea with a better factor
        with np.errstate(invalid="ignore"):
            m = 1.0 - fx / np.where((fb != 0.0) & np.isfinite(fb), fb, np.inf)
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


def bracketed_root(
    f: Callable[[FloatArray], FloatArray],
    lo: ArrayLike,
    hi: ArrayLike,
    *,
    xtol: float = 1e-15,
    maxiter: int = 200,
) -> FloatArray:
    """Roots of ``f`` bracketed element-wise by [lo, hi], for an ``f`` of whole arrays.

    ``f`` maps an array of the broadcast shape of ``lo`` and ``hi`` to one of the same shape
    (a closure over arrays of that shape); :func:`anderson_bjorck` solves it, ``f`` being
    evaluated on the whole array with the converged elements held at their roots.
    ``f(lo)`` and ``f(hi)`` should have opposite signs (or be zero) element-wise; where they
    do not, the end with the smaller |f| is returned.  Accurate to about ``xtol`` (absolute)
    in the argument.
    """
    a, b = np.broadcast_arrays(np.asarray(lo, dtype=float), np.asarray(hi, dtype=float))
    shape = a.shape
    cur = np.array(b, dtype=float, copy=True).ravel()

    def g(s: FloatArray, idx: NDArray[np.intp]) -> FloatArray:
        cur[idx] = s
        return np.asarray(f(cur.reshape(shape)), dtype=float).ravel()[idx]

    return anderson_bjorck(g, a, b, xtol=xtol, maxiter=maxiter, ftol=0.0)
