"""The characteristics of the homogeneous-inflow solutions, for drawing fig. 7.

Gajjar & Gray (2014), J. Fluid Mech. 757 (part 2 of the reference), §4–5: φ is constant on
the straight characteristics dψ/dξ = −S_r F′(φ) (4.7).  Four families are drawn, each ending
where it meets a shock, found in closed form (straight shocks) or by a vectorised bracketed
solve (the curved shock EF, (5.12)):

- from the inflow ξ = 0 (φ = φ₀), ending on AF/AE or BF/BE;
- from the base ψ = 0 (φ = 1), ending on AF or FG;
- from the surface ψ = 1 (φ = 0), ending on BF/BE, EF or FG;
- the fan rays from A (5.7), ending on EF.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .._typing import FloatArray
from ..flux import Flux, vbisect
from ..solution import Feature
from .homogeneous_fan import EFShock
from .homogeneous_geometry import dF_accurate

__all__ = ["characteristics_factory"]


def _div(num: FloatArray, den: FloatArray | float) -> FloatArray:
    """num/den where den > 0, +inf elsewhere (no floating-point warnings)."""
    num = np.asarray(num, dtype=float)
    den_a = np.broadcast_to(np.asarray(den, dtype=float), num.shape)
    out = np.full(num.shape, np.inf)
    np.divide(num, den_a, out=out, where=den_a > 0)
    return out


def _lines(
    name: str, x0: FloatArray, y0: FloatArray, x1: FloatArray, slope: FloatArray, xi_max: float
) -> list[Feature]:
    """Straight characteristics from (x0, y0) with the given slopes, ending at ξ = x1 (capped)."""
    x1 = np.minimum(x1, xi_max)
    y1 = y0 + slope * (x1 - x0)
    return [
        Feature(name, "characteristic", np.array([a, b]), np.array([c, e]))
        for a, b, c, e in zip(x0, x1, y0, y1, strict=True)
        if b > a
    ]


def characteristics_factory(
    flux: Flux, Sr: float, phi0: float, d: dict[str, float], ef: EFShock | None, xi_max: float
) -> Callable[[int], list[Feature]]:
    """``characteristics(n)``: about ``n`` characteristics (Feature kind ``"characteristic"``).

    Parameters
    ----------
    flux, Sr, phi0
        The flux, S_r and the inflow concentration.
    d : dict
        Slopes and points from :func:`~segcore.inflow.homogeneous_geometry.shock_distances`.
    ef : EFShock or None
        The curved shock EF of the fan structures.
    xi_max : float
        The end of the drawn domain.
    """
    code = int(d["code"])
    sA, sB, c1, cE = d["sA"], d["sB"], d["c1"], d["cE"]
    xi_F = float(ef.xi_F) if ef is not None else d["xi_F"]
    xi_E = d["xi_E"]
    c0 = -Sr * float(flux.dF(0.0))  # < 0: the large-particle characteristics (4.7)
    c_in = -Sr * float(dF_accurate(flux, phi0))
    trivial = phi0 in (0.0, 1.0)

    def build(n: int = 20) -> list[Feature]:
        k = max(int(n) // 4, 1)
        u = (np.arange(k) + 0.5) / k
        out: list[Feature] = []
        zeros = np.zeros(k)
        if trivial:  # a uniform pure state: the characteristics cross the whole domain
            x1 = np.minimum(_div(1.0 - u, c_in), _div(u, -c_in)) if c_in != 0 else zeros + xi_max
            return _lines("inflow", zeros, u, x1, np.full(k, c_in), xi_max)

        # 1. from the inflow ξ = 0 at φ₀: to AF (three shocks) or AE, or to BF/BE (5.2), (5.3)
        s_low = sA if code == 0 else cE
        x1 = np.minimum(_div(u, s_low - c_in), _div(1.0 - u, c_in + sB))
        out += _lines("phi0", zeros, u, x1, np.full(k, c_in), xi_max)

        xs = u * xi_max
        # 2. from the base ψ = 0 at φ = 1, slope c1 = −S_r F′(1): to AF, else to FG (5.5)
        if c1 > 0:
            to_FG = xs + phi0 / c1
            if code == 0:
                x_af = _div(c1 * xs, c1 - sA)
                x1 = np.where(x_af <= xi_F, x_af, to_FG)
            else:
                x1 = to_FG if math.isfinite(xi_F) else np.full(k, np.inf)
            out += _lines("phi1", xs, zeros, x1, np.full(k, c1), xi_max)

        # 3. from the surface ψ = 1 at φ = 0, slope c0 < 0: to BF/BE, EF or FG
        x_b = _div(-c0 * xs, -c0 - sB)  # 1 + c0(ξ − ξ0) = 1 − sB ξ
        corner = xi_F if code == 0 else xi_E
        to_FG = xs + (1.0 - phi0) / -c0
        x1 = np.where(x_b <= corner, x_b, to_FG)
        if code > 0 and ef is not None:
            past_F = math.isfinite(xi_F) & (1.0 + c0 * (xi_F - xs) >= phi0)
            on_EF = (x_b > corner) & ~past_F
            if np.any(on_EF):
                x1[on_EF] = _top_on_EF(ef, Sr, flux, c0, xs[on_EF])
        out += _lines("phi0-top", xs, np.ones(k), x1, np.full(k, c0), xi_max)

        # 4. the fan rays from A (5.7), ending on EF (5.12)
        if code > 0 and ef is not None and ef.top < 1.0:
            phs = ef.top + u * (1.0 - ef.top)
            slope = -Sr * dF_accurate(flux, phs)
            x1 = np.asarray(ef.xi_of(phs), dtype=float)
            out += _lines("fan", zeros, zeros, x1, slope, xi_max)
        return out

    return build


def _top_on_EF(ef: EFShock, Sr: float, flux: Flux, c0: float, xs: FloatArray) -> FloatArray:
    """ξ where the surface characteristics from (ξ0, 1) meet EF, by bisection in φ on EF."""
    lo = np.full_like(xs, ef.top)
    if math.isfinite(ef.xi_F):
        hi = np.ones_like(xs)
    else:  # find the φ on EF at which ξ_EF exceeds the line's arrival at ψ = 0
        x_zero = xs + 1.0 / -c0
        hi = vbisect(
            lambda p: np.minimum(ef.xi_of(p), 1e300) - x_zero,
            lo,
            np.full_like(xs, ef.phi_end),
            xtol=1e-12,
        )

    def h(p: FloatArray) -> FloatArray:
        xe = np.minimum(ef.xi_of(p), 1e300)
        return -Sr * dF_accurate(flux, p) * xe - (1.0 + c0 * (xe - xs))

    ph = vbisect(h, lo, hi, xtol=1e-14)
    return np.asarray(ef.xi_of(ph), dtype=float)
