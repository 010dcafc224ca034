"""The 'lens-tail' breaking-wave structure (Γ < γ ≤ 1, or any flux with φ_E < φ_R).

Gajjar et al. (2016), J. Fluid Mech. 794 (part 4 of the reference), §2.3 and appendix B.

Lower domain: the fan CDEAC about C (2.9), bounded by the shock DE (2.15) for φ ∈ [0, φ_E]
and the semi-shock EA (2.24)–(2.25) for φ ∈ [φ_E, φ_R]; upstream of EA the non-centred fan
EAFE of image concentrations φ° (2.27), which meets the no-mean-flow line at ξ_FA (2.28).
Upper domain: the compression wave FGAF (2.30), the fan AGBCA about A (2.17) for
φ ∈ [φ_R, φ_R°°], the shock AG between them (2.31)–(2.32)/(B 11), integrated numerically,
the shock GB (2.34) and the shock BC (2.35)–(2.36).

For the cubic flux EA, FA and ξ̃′_FA use the closed forms (2.25), (2.28), (B 12)–(B 13);
any other flux integrates (2.24) numerically.  Checked errata (see devlog): (B 2), (B 6),
(B 11), (2.31) carry ξ_F where the fan AGBCA is centred at ξ_A; (2.36) gives
𝒢 = (ξ_C − ξ_A)F(φ_R) where 𝒢 = (ξ_A − ξ_C)F(φ_R) (its closed form is right), and (2.35b)
then reads ψ_BC = ψ_R + F′𝒢/(F − φF′), as (2.17) requires.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import integrate, interpolate, optimize

from .._typing import FloatArray
from ..flux import CubicFlux, Flux, defined, vbisect
from ._roots import illinois
from .lens import LensStructure
from .lens_tail_features import LensTailDescription
from .shock_ag import ShockAG

__all__ = ["LensTailStructure", "upper_image"]


def upper_image(flux: Flux, phi: float | FloatArray) -> FloatArray:
    """Image φ° ∈ [φ_inf, 1] of φ ∈ [φ_E, φ_R] (1.8); closed form (1.9) for the cubic."""
    p = np.asarray(phi, dtype=float)
    if isinstance(flux, CubicFlux):
        return 0.5 * ((1.0 + flux.gamma) / flux.gamma - p)  # (1.9)
    pi = defined(flux.phi_inf, "phi_inf")

    def g(s: FloatArray) -> FloatArray:
        return flux.dF(s) * (p - s) - (flux.F(p) - flux.F(s))

    return vbisect(g, np.full_like(p, pi), np.ones_like(p))


class LensTailStructure(LensTailDescription, ShockAG, LensStructure):
    """The lens-tail of §2.3 (shares the lower fan and shock BC formulas with the lens)."""

    def __init__(self, flux: Flux, psi_R: float, xi_C: float, n_table: int = 801) -> None:
        self.flux = flux
        self.psi_R = float(psi_R)
        self.xi_C = float(xi_C)
        self.convex = False
        self.name = "lens-tail"
        F, dF = flux.F, flux.dF
        self.phi_R = float(flux.phi_max)
        self.phi_E = defined(flux.phi_D, "phi_D")  # (1.10b)
        self.phi_M = defined(flux.phi_crit, "phi_crit")  # (1.10a)
        self.F_R = float(F(self.phi_R))
        self.cubic = isinstance(flux, CubicFlux)
        pR, xC = self.psi_R, self.xi_C
        self.xi_D = xC + pR / float(dF(0.0))  # (2.10)
        self.xi_E = float(self.xi_DA(np.asarray(self.phi_E)))  # (2.23a)
        self.psi_E = float(self.psi_lower_fan(np.asarray(self.phi_E), self.xi_E))  # (2.23b)
        if not self.cubic:
            self._tabulate_EA(n_table)
        self.xi_A = float(self.xi_EA(np.asarray(self.phi_R)))  # (2.26)
        # F′(1) = 0 (γ = 1): the φ_E° = 1 characteristic is horizontal, the tail unbounded
        self.finite_tail = float(dF(1.0)) < -1e-12
        with np.errstate(divide="ignore", invalid="ignore"):
            xf = float(self.xi_FA(np.asarray(self.phi_E))) if self.finite_tail else -np.inf
        self.xi_F = xf if np.isfinite(xf) else -np.inf  # (2.29)
        self.finite_tail = np.isfinite(self.xi_F)
        self.phi_Ro = float(upper_image(flux, np.asarray(self.phi_R)))
        self.phi_Roo = float(flux.image(np.asarray(self.phi_Ro)))
        # (2.36) with the sign fixed: 𝒢 = (ξ_A − ξ_C) F(φ_R)
        self.Gc = (self.xi_A - self.xi_C) * self.F_R
        # just above Γ the tail is O((φ_R − φ_E)²) long and (B 11) is ill-conditioned: AG
        # shrinks to A and GB to the φ_R°° ray from A (the semi-shock AB of §2.2 at γ = Γ)
        self.degenerate = (self.phi_R - self.phi_E) < 1e-4
        if self.degenerate:
            self.ag_left = np.array([self.phi_Ro, 1.0])
            self.ag_right = np.array([self.phi_Roo, self.phi_Roo])
            self.ag_xi = np.array([self.xi_A, self.xi_A])
            self.ag_psi = np.array([pR, pR])
            self.phi_G, self.xi_G, self.psi_G = self.phi_Roo, self.xi_A, pR
            self.phi_B = self.phi_Roo
        else:
            self._integrate_AG(n_table)
            self.phi_B = float(
                optimize.brentq(
                    lambda p: float(self.psi_upper_fan(np.asarray(p), self.xi_BC(np.asarray(p)))),
                    self.phi_R + 1e-12,
                    self.phi_G,
                    xtol=1e-15,
                )
            )
        self.xi_B = float(self.xi_BC(np.asarray(self.phi_B)))
        self.phi_top = self.phi_Roo

    # -- the semi-shock EA and the tail geometry ----------------------------------------
    def _tabulate_EA(self, n: int) -> None:
        """Integrate (2.24) for ln(ξ_C − ξ) from E (φ_E) to A (φ_R) for a general flux."""
        f = self.flux
        grid = np.linspace(self.phi_E, self.phi_R, n)
        # the image map φ → φ° and its inverse, tabulated once (monotone decreasing)
        po_grid = upper_image(f, grid)
        self._img_spline = interpolate.CubicSpline(grid, po_grid)
        self._inv_img_spline = interpolate.CubicSpline(po_grid[::-1], grid[::-1])

        def rhs(p: float, y: FloatArray) -> list[float]:
            po = self._img_spline(p)
            return [float(f.d2F(p) / (f.dF(po) - f.dF(p)))]

        sol = integrate.solve_ivp(
            rhs,
            (self.phi_E, self.phi_R),
            [np.log(self.xi_C - self.xi_E)],
            t_eval=grid,
            rtol=1e-11,
            atol=1e-13,
            method="DOP853",
        )
        self._ea_spline = interpolate.CubicSpline(grid, sol.y[0])
        po = po_grid
        xfa = self._xi_FA_from(grid, po, self.xi_C - np.exp(sol.y[0]))
        self._fa_spline = interpolate.CubicSpline(grid, xfa)

    def _xi_FA_from(self, phi: FloatArray, po: FloatArray, xea: FloatArray) -> FloatArray:
        # (2.27) at ψ = ψ_R
        psi_ea = self.psi_lower_fan(phi, xea)
        return xea + (psi_ea - self.psi_R) / self.flux.dF(po)

    def xi_EA(self, phi: FloatArray) -> FloatArray:
        """Semi-shock EA, implicit in the fan concentration φ ∈ [φ_E, φ_R] (2.25a)."""
        p = np.asarray(phi, dtype=float)
        if isinstance(self.flux, CubicFlux):  # self.cubic, narrowed
            g, A = self.flux.gamma, self.flux.A
            c2 = np.cbrt((3 * g * p - (1 + g)) ** 2)  # cheap form of w^(8/3)
            c2 *= c2
            return self.xi_C + self.psi_R * g * g / A * np.cbrt(256.0 / (2 * g - 1)) / (c2 * c2)
        return self.xi_C - np.exp(self._ea_spline(p))

    def phi_EA_of_xi(self, xi: FloatArray) -> FloatArray:
        """The semi-shock concentration at downstream position ξ (inverse of (2.25a))."""
        x = np.clip(np.asarray(xi, dtype=float), self.xi_A, self.xi_E)
        if isinstance(self.flux, CubicFlux):
            g, A = self.flux.gamma, self.flux.A
            K = self.psi_R * g * g / A * np.cbrt(256.0 / (2 * g - 1))
            ratio = np.where(x < self.xi_C, K / np.minimum(x - self.xi_C, -1e-300), 0.0)
            w = -(ratio**0.375)  # ξ − ξ_C = K w^(-8/3), w = 3γφ − (1+γ) < 0
            return np.clip((w + 1.0 + g) / (3.0 * g), self.phi_E, self.phi_R)
        lo, hi = np.full_like(x, self.phi_E), np.full_like(x, self.phi_R)
        return illinois(lambda p, i: self.xi_EA(p) - x[i], lo, hi)

    def psi_EA(self, phi: FloatArray) -> FloatArray:
        """Height of the semi-shock EA (2.25b)."""
        return self.psi_lower_fan(phi, self.xi_EA(phi))

    def phio(self, phi: float | FloatArray) -> FloatArray:
        """The image concentration φ° of a semi-shock concentration φ (1.9)."""
        if self.cubic:
            return upper_image(self.flux, phi)
        return self._img_spline(np.asarray(phi, dtype=float))

    def xi_FA(self, phi: FloatArray) -> FloatArray:
        """Where the φ° characteristic from EA meets ψ = ψ_R (2.28)."""
        p = np.asarray(phi, dtype=float)
        if isinstance(self.flux, CubicFlux):
            g = self.flux.gamma
            c2 = np.cbrt((3 * g * p - (1 + g)) ** 2)
            return (
                self.xi_C
                - self.psi_R * g / self.flux.dF(self.phio(p)) * np.cbrt(4.0 / (2 * g - 1)) / c2
            )
        return self._fa_spline(p)

    def slope_FA(self, phi: FloatArray) -> FloatArray:
        """F′(φ°)(ξ_FA − ξ_C), finite even where F′(φ°) → 0 and ξ_FA → −∞ (γ = 1), (2.28)."""
        p = np.asarray(phi, dtype=float)
        if isinstance(self.flux, CubicFlux):
            g = self.flux.gamma
            c2 = np.cbrt((3 * g * p - (1 + g)) ** 2)
            return -self.psi_R * g * np.cbrt(4.0 / (2 * g - 1)) / c2
        return self.flux.dF(self.phio(p)) * (self._fa_spline(p) - self.xi_C)

    def dxi_FA(self, phi: FloatArray) -> FloatArray:
        """dξ_FA/dφ (from (B 13) for the cubic, via dφ°/dφ = −1/2)."""
        p = np.asarray(phi, dtype=float)
        if isinstance(self.flux, CubicFlux):
            g, f = self.flux.gamma, self.flux
            q = self.phio(p)
            w = 1 + g - 3 * g * q
            dq = (
                self.psi_R
                * g
                * (f.d2F(q) * w - 2 * g * f.dF(q))
                / (f.dF(q) ** 2 * np.cbrt((2 * g - 1) * w**5))
            )  # (B 13)
            return -0.5 * dq
        return self._fa_spline(p, 1)

    def phi_of_image(self, q: FloatArray) -> FloatArray:
        """The semi-shock concentration φ ∈ [φ_E, φ_R] whose image is q ∈ [φ_R°, 1]."""
        q = np.asarray(q, dtype=float)
        if isinstance(self.flux, CubicFlux):
            g = self.flux.gamma
            return (1.0 + g) / g - 2.0 * q
        return self._inv_img_spline(q)

    def xi_GB(self, phi: FloatArray) -> FloatArray:
        """Shock GB, φ ∈ [φ_B, φ_G] (2.34a)."""
        F, dF = self.flux.F, self.flux.dF
        G = lambda p: F(p) + (1.0 - p) * dF(p)  # noqa: E731
        return self.xi_A + G(self.phi_G) / G(phi) * (self.xi_G - self.xi_A)

    def xi_BC(self, phi: FloatArray) -> FloatArray:
        """Shock BC, φ ∈ [φ_R, φ_B] (2.35a) with 𝒢 from (2.36)."""
        F, dF = self.flux.F, self.flux.dF
        Gc = (self.xi_A - self.xi_C) * self.F_R
        return self.xi_A - Gc / (F(phi) - phi * dF(phi))

    def xi_upper_shock(self, phi: FloatArray) -> FloatArray:
        """The shock ending the A-fan ray of concentration φ: BC, GB or AG."""
        phi = np.asarray(phi, dtype=float)
        if phi.ndim == 0:
            return np.asarray(self.xi_upper_shock(phi[None])[0])
        out = np.empty(phi.shape)
        bc = phi <= self.phi_B
        ag = phi > self.phi_G
        gb = ~bc & ~ag
        out[bc] = self.xi_BC(phi[bc])  # each shock only on its own rays
        if np.any(gb):
            out[gb] = self.xi_GB(phi[gb])
        if np.any(ag):
            out[ag] = self.xi_AG_right(phi[ag])
        return out

    # -- implicit characteristic families of the tail ------------------------------------
    def _g_eafe(self, s: FloatArray, x: FloatArray, p: FloatArray) -> FloatArray:
        """Residual of (2.27) for semi-shock concentration s at the point (x, p)."""
        xe = self.xi_EA(s)
        return self.psi_lower_fan(s, xe) - self.flux.dF(self.phio(s)) * (x - xe) - p

    def _g_fgaf(self, s: FloatArray, x: FloatArray, p: FloatArray) -> FloatArray:
        """Residual of (2.30) for semi-shock concentration s at the point (x, p)."""
        return self.psi_R - self.flux.dF(self.phio(s)) * (x - self.xi_C) + self.slope_FA(s) - p

    def _solve(
        self, g, x: FloatArray, p: FloatArray, lo: FloatArray, hi: FloatArray
    ) -> tuple[FloatArray, NDArray[np.bool_]]:
        """Solve g(s; x, p) = 0 on [lo, hi] where bracketed: (roots on the mask, mask)."""
        glo, ghi = g(lo, x, p), g(hi, x, p)
        ok = np.sign(glo) * np.sign(ghi) <= 0
        if not np.any(ok):
            return np.empty(0), ok
        xo, po = x[ok], p[ok]
        s = illinois(lambda t, i: g(t, xo[i], po[i]), lo[ok], hi[ok], glo=glo[ok], ghi=ghi[ok])
        return s, ok

    # -- the field ----------------------------------------------------------------------
    def phi_lower(self, xi: FloatArray, psi: FloatArray) -> FloatArray:
        phi, right = self.lower_fan(xi, psi)
        shock = np.where(
            phi <= self.phi_E, self.xi_DA(phi), self.xi_EA(np.maximum(phi, self.phi_E))
        )
        inside = xi >= shock
        out = np.where(right, 0.0, np.where(inside, phi, 1.0))
        # the non-centred fan EAFE: solve (2.27) for the semi-shock concentration
        cand = ~right & ~inside & (xi <= self.xi_E)
        if self.finite_tail:  # right of the fan edge EF
            cand &= (xi >= self.xi_F) & (
                psi <= self.psi_E - float(self.flux.dF(1.0)) * (xi - self.xi_E)
            )
        if np.any(cand):
            x, p = xi[cand], psi[cand]
            # only characteristics that start on EA at or right of ξ reach the point
            s, ok = self._solve(
                self._g_eafe, x, p, np.full_like(x, self.phi_E), self.phi_EA_of_xi(x)
            )
            vals = out[cand]
            vals[ok] = self.phio(s)
            out[cand] = vals
        return out

    def phi_upper(self, xi: FloatArray, psi: FloatArray) -> FloatArray:
        phi, left = self.upper_fan(xi, psi, self.phi_Roo)
        shock = self.xi_upper_shock(phi)
        in_fan = ~left & (xi <= shock)
        large = ~left & ~in_fan & (phi <= self.phi_B)
        out = np.where(in_fan, phi, np.where(large, 0.0, 1.0))
        cand = ~in_fan & ~large & (xi <= self.xi_G)
        if self.finite_tail:  # right of the compression edge FG
            cand &= (xi >= self.xi_F) & (
                psi <= self.psi_R - float(self.flux.dF(1.0)) * (xi - self.xi_F)
            )
        if np.any(cand):
            x, p = xi[cand], psi[cand]
            s, ok = self._solve(
                self._g_fgaf, x, p, np.full_like(x, self.phi_E), np.full_like(x, self.phi_R)
            )
            q = self.phio(s)
            good = x[ok] <= self.xi_AG_left(q) + 1e-12  # before the shock AG
            vals = out[cand]
            sub = vals[ok]
            sub[good] = q[good]
            vals[ok] = sub
            out[cand] = vals
        return out
