"""Shock AG of the lens-tail: (2.31)–(2.32) / (B 11) integrated numerically.

Gajjar et al. (2016), J. Fluid Mech. 794 (part 4 of the reference), §2.3 and appendix B.  The
compression wave FGAF (2.30) meets the fan AGBCA about A (2.17) in the shock AG; (B 11) gives
the fan state φ_right along it as a function of the compression state φ_left from A (φ_R°,
φ_R°°) to G (φ_left = 1).  Erratum: (B 2), (B 6), (2.31) and (B 11) carry ξ_F where the fan
is centred at ξ_A.  A mixin of :class:`~segcore.waves.lens_tail.LensTailStructure`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from scipy import integrate, interpolate

from .._typing import FloatArray
from ..flux import CubicFlux

if TYPE_CHECKING:
    from ..flux import Flux

__all__ = ["ShockAG"]

_Curve = Callable[[FloatArray], FloatArray]


class ShockAG:
    """Integration and interpolation of the shock AG (needs the tail geometry of its host)."""

    # set by LensTailStructure / LensStructure (the classes this one is mixed into)
    flux: Flux
    psi_R: float
    xi_A: float
    xi_C: float
    phi_Ro: float
    phi_Roo: float
    cubic: bool
    finite_tail: bool
    degenerate: bool
    _img_spline: Any  # scipy CubicSpline of φ → φ° (general flux only)
    xi_FA: _Curve
    dxi_FA: _Curve
    phi_of_image: _Curve

    # -- shock AG (2.31)–(2.32) / (B 11) --------------------------------------------------
    def _integrate_AG(self, n: int) -> None:
        f = self.flux
        F, dF, d2F = f.F, f.dF, f.d2F
        X = self.xi_A  # the fan AGBCA is centred at A (erratum: printed ξ_F)

        def xt(q: float) -> float:
            return float(self.xi_FA(self.phi_of_image(np.asarray(q))))

        def xtp(q: float) -> float:
            p = self.phi_of_image(np.asarray(q))
            dpdq = 1.0 / float(self._img_spline(p, 1)) if not self.cubic else -2.0
            return float(self.dxi_FA(p)) * dpdq

        def rhs(q: float, y: FloatArray) -> list[float]:
            r = y[0]
            c = -(F(q) - F(r)) / (q - r)  # (B 3)
            fq, fr, f2q, f2r = dF(q), dF(r), d2F(q), d2F(r)
            br = fr * f2q / (fq * f2r) - (fq - fr) / f2r * xtp(q) / (xt(q) - X)
            return [float((c + fr) / (c + fq) * br)]  # (B 11)

        if self.cubic:
            rhs = self._cubic_rhs_AG()  # the same (B 11) in scalar float arithmetic

        q0, rA = self.phi_Ro, self.phi_Roo
        # AG leaves A tangent to the fan (entropy condition), so (B 11) is 0·∞ there: start a
        # little along it with the limiting slope dφ_right/dφ_left = (2/3) d(φ°)/dφ at A, from
        # ξ̃_FA − ξ_A ~ δ² (ξ′_FA(φ_R) = 0); deviations decay like δ⁻² away from A.
        d = 1e-3 * (1.0 - q0)
        k = 2.0 * float(dF(q0) - dF(rA)) / (3.0 * (q0 - rA) * float(d2F(rA)))
        q1 = 1.0 if self.finite_tail else 1.0 - 1e-6
        r0 = rA + k * d
        qs = q0 + d + (q1 - q0 - d) * np.linspace(0.0, 1.0, n) ** 2  # clustered at A
        sol = integrate.solve_ivp(
            rhs, (q0 + d, q1), [r0], t_eval=qs, rtol=1e-11, atol=1e-13, method="DOP853"
        )
        if not sol.success or sol.y.shape[1] != n:
            raise RuntimeError(f"integration of shock AG (B 11) failed: {sol.message}")
        rs = sol.y[0]
        qs = np.concatenate([[q0], qs])
        rs = np.concatenate([[self.phi_Roo], rs])
        xtq = np.asarray(self.xi_FA(self.phi_of_image(qs)), dtype=float)
        fq, fr = dF(qs), dF(rs)
        self.ag_left, self.ag_right = qs, rs
        self.ag_xi = (fq * xtq - fr * X) / (fq - fr)  # (2.31a)
        self.ag_psi = self.psi_R - fq * fr / (fq - fr) * (xtq - X)  # (2.31b)
        self.ag_xi[0], self.ag_psi[0] = X, self.psi_R
        self.phi_G = float(rs[-1])
        self.xi_G, self.psi_G = float(self.ag_xi[-1]), float(self.ag_psi[-1])

    def _cubic_rhs_AG(self) -> Any:
        """(B 11) for the cubic with ξ̃_FA (2.28) and its derivative (B 13) in closed form.

        With φ = φ_left's preimage on EA, φ° = φ_left (1.9), so ξ̃_FA(q) = ξ_C −
        ψ_R γ ∛(4/(2γ−1)) / (F′(q) ∛((2(1+γ−3γq))²)) and dξ̃_FA/dq follows from (B 13)
        with dφ/dq = −2.  Plain floats: ~10× cheaper per call than the array functions.
        """
        fl = cast(CubicFlux, self.flux)  # only called when self.cubic
        A, g = float(fl.A), float(fl.gamma)
        X, xC, pR = float(self.xi_A), float(self.xi_C), float(self.psi_R)
        kc = math.cbrt(4.0 / (2.0 * g - 1.0))
        g1, g2 = 1.0 + g, 2.0 * g - 1.0

        def rhs(q: float, y: FloatArray) -> list[float]:
            r = float(y[0])
            Fq = A * q * (1.0 - q) * (1.0 - g * q)
            Fr = A * r * (1.0 - r) * (1.0 - g * r)
            fq = A * (3.0 * g * q * q - 2.0 * g1 * q + 1.0)
            fr = A * (3.0 * g * r * r - 2.0 * g1 * r + 1.0)
            f2q = A * (6.0 * g * q - 2.0 * g1)
            f2r = A * (6.0 * g * r - 2.0 * g1)
            w = g1 - 3.0 * g * q
            xt = xC - pR * g * kc / (fq * math.cbrt(4.0 * w * w))  # (2.28)
            xtp = pR * g * (f2q * w - 2.0 * g * fq) / (fq * fq * math.cbrt(g2 * w**5))  # (B 13)
            c = -(Fq - Fr) / (q - r)  # (B 3)
            br = fr * f2q / (fq * f2r) - (fq - fr) / f2r * xtp / (xt - X)
            return [(c + fr) / (c + fq) * br]  # (B 11)

        return rhs

    def xi_AG_right(self, phi: FloatArray) -> FloatArray:
        """ξ on AG where the fan concentration (right state) is φ ∈ [φ_G, φ_R°°]."""
        return self._ag_splines()[0](np.clip(phi, self.ag_right[-1], self.ag_right[0]))

    def xi_AG_left(self, q: FloatArray) -> FloatArray:
        """ξ on AG where the compression-wave concentration (left state) is q ∈ [φ_R°, 1]."""
        return self._ag_splines()[1](np.clip(q, self.ag_left[0], self.ag_left[-1]))

    def ag_right_of_left(self, q: FloatArray) -> FloatArray:
        """The fan state φ_right on AG where the compression state is φ_left = q (2.32)."""
        return self._ag_splines()[2](np.clip(q, self.ag_left[0], self.ag_left[-1]))

    def _ag_splines(self) -> tuple[Any, Any, Any]:
        """Monotone cubic interpolants of the AG table (ξ(φ_right), ξ(φ_left), φ_right(φ_left))."""
        sp = getattr(self, "_ag_sp", None)
        if sp is None:
            if self.degenerate:
                c = lambda v: lambda x: np.full_like(np.asarray(x, dtype=float), v)  # noqa: E731
                sp = (c(self.xi_A), c(self.xi_A), c(self.phi_Roo))
            else:
                P = interpolate.PchipInterpolator
                sp = (
                    P(self.ag_right[::-1], self.ag_xi[::-1]),
                    P(self.ag_left, self.ag_xi),
                    P(self.ag_left, self.ag_right),
                )
            self._ag_sp = sp
        return sp
