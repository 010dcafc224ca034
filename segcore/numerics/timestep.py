"""Strong-stability-preserving Runge–Kutta steps (Shu & Osher 1988; Gottlieb, Shu & Tadmor 2001).

Each scheme is a convex combination of forward-Euler stages v ↦ v + Δ(v), so any bound
(0 ≤ φ ≤ 1) or TVD property of the Euler stage at CFL ν carries over at the same CFL ν (SSP
coefficient 1).  The stage increment Δ(v) is supplied by the caller:

- explicit: Δ(v) = Δt L(v);
- with a stiff linear operator D (diffusion), the backward-Euler stage
  v ↦ (I − Δt D)⁻¹ (v + Δt L(v)), whose increment is Δ(v) = (I − Δt D)⁻¹ Δt (L(v) + D v).
  The stage is bound preserving (I − Δt D is an M-matrix), and every steady state of the
  semi-discrete equations (L + D)v = 0 is an exact fixed point of the step for any Δt.

:func:`ssp_increment` returns the whole step as u^{n+1} − u^n = Σ b_k Δ(v_k).  Each Δ is a
difference of face fluxes, so it sums to zero to round-off; :func:`kahan_add` then adds it
to u with a per-cell compensation term, so that the round-off of storing u near 0 or 1 does
not accumulate into a mass drift over millions of steps.
"""

from __future__ import annotations

from collections.abc import Callable

from .._typing import FloatArray

__all__ = ["SSP_SCHEMES", "ssp_increment", "kahan_add"]


#: scheme name → number of stages
SSP_SCHEMES = {"euler": 1, "ssprk2": 2, "ssprk3": 3}


def ssp_increment(
    inc: Callable[[FloatArray], FloatArray], u: FloatArray, scheme: str = "ssprk2"
) -> FloatArray:
    """The increment u^{n+1} − u^n of one SSP Runge–Kutta step built from Euler stages.

    Parameters
    ----------
    inc : callable
        The Euler-stage increment Δ(v) (see the module docstring).
    u : ndarray
        The state at the start of the step; not modified.
    scheme : {"euler", "ssprk2", "ssprk3"}
        Forward Euler, Heun's SSP-RK(2,2) (b = ½, ½), or Shu–Osher SSP-RK(3,3)
        (b = ⅙, ⅙, ⅔).
    """
    if scheme == "euler":
        return inc(u)
    if scheme == "ssprk2":
        d0 = inc(u)
        d1 = inc(u + d0)
        d0 += d1
        d0 *= 0.5
        return d0
    if scheme == "ssprk3":
        d0 = inc(u)
        d1 = inc(u + d0)
        d2 = inc(u + 0.25 * (d0 + d1))
        return (d0 + d1) / 6.0 + (2.0 / 3.0) * d2
    raise ValueError(f"scheme must be one of {', '.join(SSP_SCHEMES)}, got {scheme!r}")


def kahan_add(u: FloatArray, comp: FloatArray, delta: FloatArray) -> None:
    """u += delta in place with Kahan compensation ``comp`` (updated in place)."""
    y = delta - comp
    t = u + y
    comp[...] = (t - u) - y
    u[...] = t
