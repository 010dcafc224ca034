"""The centred fan AEFA and the curved shock EF of homogeneous inflow.

Gajjar & Gray (2014), J. Fluid Mech. 757 (part 2 of the reference), §5.2–5.3: the fan
(5.7) centred at A, in which φ is constant on rays ψ = −S_r F′(φ) ξ, and the shock EF
between the fan and the large-particle layer, governed by the ODE (5.11) with the first
integral (5.12).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from .._typing import FloatArray
from ..flux import CubicFlux, Flux, vbisect
from .homogeneous_geometry import minus_dF1, tangent_intercept

__all__ = ["EFShock", "ef_shock", "fan_inverse"]


def fan_inverse(
    flux: Flux, Sr: float, phi_top: float
) -> Callable[[FloatArray], tuple[FloatArray, FloatArray]]:
    """c ↦ (φ, 1 − φ) inside the fan: the root of −S_r F′(φ) = c on [φ_top, 1] (5.7).

    F′ increases on [φ_inf, 1] (F″ > 0), so the root is unique.  For the cubic, q = 1 − φ
    is the smaller root of F′(1 − q)/A_γ = 3γq² + (2 − 4γ)q − (1 − γ) = s, rationalised so
    that q keeps full relative precision as φ → 1 (needed when F′(1) → 0, γ → 1); otherwise
    a vectorised safeguarded Newton solve.
    """
    if isinstance(flux, CubicFlux):
        g, A = flux.gamma, flux.A
        qmax = 1.0 - phi_top

        def inv(c: FloatArray) -> tuple[FloatArray, FloatArray]:
            # in-place arithmetic: few fresh temporaries on a raster-sized array
            C = np.array(c, dtype=float)  # a fresh (possibly 0-d) array, used in place
            C *= 1.0 / (Sr * A)  # −s, s = F′/A ≤ −(1 − γ) on the branch
            C -= 1.0 - g
            np.maximum(C, 0.0, out=C)  # C = −((1 − γ) + s) ≥ 0
            mb = 4.0 * g - 2.0  # −b ≥ 0 for γ ≥ 1/2
            den = np.empty_like(C)
            np.multiply(C, -12.0 * g, out=den)
            den += mb * mb
            np.maximum(den, 0.0, out=den)
            np.sqrt(den, out=den)
            den += mb
            np.maximum(den, 1e-300, out=den)
            C *= 2.0
            C /= den  # q = 2C/(−b + √(b² − 12γC)), the smaller root
            np.clip(C, 0.0, qmax, out=C)
            return 1.0 - C, C

        return inv

    d_lo, d_hi = (float(v) for v in flux.dF(np.array([phi_top, 1.0])))

    def inv_general(c: FloatArray) -> tuple[FloatArray, FloatArray]:
        # safeguarded Newton on F′(φ) = s inside the shrinking bracket [a, b]
        s = np.clip(-np.asarray(c, dtype=float) / Sr, d_lo, d_hi)
        a = np.full_like(s, phi_top)
        b = np.ones_like(s)
        span = d_hi - d_lo
        x = phi_top + (1.0 - phi_top) * ((s - d_lo) / span if span > 0 else 0.5 + 0 * s)
        for _ in range(80):
            f = flux.dF(x) - s
            a = np.where(f < 0, x, a)
            b = np.where(f > 0, x, b)
            d2 = flux.d2F(x)
            newton = np.zeros_like(x)  # the step f/F″ (0 where F″ ≤ 0: bisect instead)
            np.divide(f, d2, out=newton, where=d2 > 0)
            newton = x - newton
            ok = (d2 > 0) & (newton >= a) & (newton <= b)
            xn = np.where(ok, newton, 0.5 * (a + b))
            xn = np.where(f == 0, x, xn)
            done = np.max(np.abs(xn - x), initial=0.0) < 1e-14
            x = xn
            if done:
                break
        return x, 1.0 - x

    return inv_general


class EFShock:
    """The shock EF, ξ_EF(φ) for φ ∈ [φ_top, 1], ψ_EF = −S_r F′(φ) ξ_EF (5.12).

    ``method="closed"`` evaluates the first integral ξ_EF = φ₀/(S_r G(φ)), G = F − φF′
    (5.12a); ``method="ode"`` integrates (5.11), d ln ξ/dφ = φF″/G, from ξ(φ_top) = ξ_E with
    :func:`~scipy.integrate.solve_ivp` (DOP853, dense output).  When G(1) = −F′(1) = 0 the
    ODE is integrated to φ = 1 − 10⁻⁶ and ξ_EF = ∞ beyond.
    """

    def __init__(
        self, flux: Flux, Sr: float, phi0: float, phi_top: float, xi_E: float, method: str
    ) -> None:
        self.flux, self.Sr, self.phi0, self.top, self.xi_E = flux, Sr, phi0, phi_top, xi_E
        self.method = method
        G1 = minus_dF1(flux)  # G(1) = −F′(1)
        # the ODE is integrated to φ = 1 unless F′(1) ≈ 0, where ln ξ → ∞ (fan infinitely wide)
        self.phi_end = 1.0 if (method == "closed" or G1 > 1e-8) else 1.0 - 1e-6
        self._sol: Any = None
        if method == "ode" and self.phi_end > phi_top and math.isfinite(xi_E):

            def rhs(ph: float, y: FloatArray) -> list[float]:
                return [float(ph * flux.d2F(ph) / tangent_intercept(flux, ph))]  # (5.11)

            self._sol = solve_ivp(
                rhs,
                (phi_top, self.phi_end),
                [math.log(xi_E)],
                method="DOP853",
                rtol=1e-12,
                atol=1e-12,
                dense_output=True,
            ).sol
        # ξ_F: the end of EF at φ = 1 (5.13)
        if G1 <= 0.0:
            self.xi_F = math.inf
        elif self.phi_end == 1.0:
            self.xi_F = float(self.xi_of(np.array(1.0)))
        else:
            self.xi_F = phi0 / (Sr * G1)

    def _closed(self, ph: FloatArray) -> FloatArray:
        G = tangent_intercept(self.flux, ph)
        out = np.full(ph.shape, np.inf)
        np.divide(self.phi0, self.Sr * G, out=out, where=G > 0)  # (5.12a)
        return out

    def xi_of(self, phi: FloatArray) -> FloatArray:
        """ξ at which the φ characteristic of the fan meets EF (vectorised)."""
        ph = np.asarray(phi, dtype=float)
        if self.method == "closed" or self._sol is None:
            out = self._closed(ph)
            if self.method != "closed":
                out = np.where(ph <= self.top, self.xi_E, out)
            return out
        pc = np.clip(ph, self.top, self.phi_end)
        y = np.asarray(self._sol(pc.ravel()), dtype=float)[0].reshape(pc.shape)
        inside = np.exp(np.minimum(y, 700.0))
        if self.phi_end < 1.0:  # beyond the integrated range: the first integral (5.12a)
            return np.where(ph > self.phi_end, self._closed(ph), inside)
        return inside

    def inside(self, xi: FloatArray, phi: FloatArray, q: FloatArray) -> NDArray[np.bool_]:
        """True where the fan point (ξ, φ) lies before EF, ξ < ξ_EF(φ) (5.12); q = 1 − φ."""
        if self.method == "closed" and isinstance(self.flux, CubicFlux):
            g = self.flux.gamma
            G = self.flux.A * phi * phi * ((1.0 - g) + 2.0 * g * q)  # F − φF′ in q = 1 − φ
            return self.Sr * xi * G < self.phi0  # (5.12a)
        return xi < self.xi_of(phi)

    def curve(self, xi_max: float, n: int = 301) -> tuple[FloatArray, FloatArray]:
        """Samples (ξ, ψ) of EF from E to F, or to ξ = ``xi_max`` when F is farther."""
        x_end = min(self.xi_F, xi_max)
        top, end = self.top, self.phi_end
        if end <= top or not math.isfinite(self.xi_E) or x_end <= self.xi_E:
            ph = np.array([top])
        else:
            # half the samples uniform in φ, half about uniform in ξ (φ picked by
            # interpolating a fine table of the monotone ξ_EF(φ); each sample is then an
            # exact point of EF), and the end at ξ = x_end by bisection
            ph1 = np.linspace(top, end, n // 2)
            t = np.linspace(0.0, 1.0, 4001)
            grid = top + (end - top) * (1.0 - (1.0 - t) ** 2)
            xg = np.minimum(self.xi_of(grid), 1e300)
            xs = np.linspace(self.xi_E, x_end, n - n // 2)
            ph2 = np.interp(xs, xg, grid)
            if math.isfinite(self.xi_F) and x_end >= self.xi_F:
                ph_end = np.array([1.0])
            else:
                ph_end = vbisect(
                    lambda p: np.minimum(self.xi_of(p), 1e300) - x_end,
                    np.array([top]),
                    np.array([end]),
                    xtol=1e-15,
                )
            ph = np.unique(np.concatenate([ph1, ph2, ph_end]))
            ph = ph[np.concatenate([[True], np.diff(ph) > 1e-12 * (end - top)])]
        xi = self.xi_of(ph)
        keep = xi <= x_end * (1 + 1e-12)
        ph, xi = ph[keep], xi[keep]
        psi = -self.Sr * self.flux.dF(ph) * xi  # (5.12b)
        return xi, psi


def ef_shock(
    flux: Flux, Sr: float, phi0: float, phi_top: float, xi_E: float, method: str
) -> EFShock:
    """Build the :class:`EFShock` of a fan structure."""
    return EFShock(flux, Sr, phi0, phi_top, xi_E, method)
