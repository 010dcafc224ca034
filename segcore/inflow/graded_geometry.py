"""Geometry of the normally graded inflow solution: named points, shocks and φ(ξ, ψ).

Gajjar & Gray (2014), J. Fluid Mech. 757 (part 2 of the reference), §6, (6.1)–(6.26).

Inflow (6.1): φ = 1 (small) for ψ ≥ ψ_A above φ = 0 (large).  A fan centred at A = (0, ψ_A)
carries φ ∈ [0, s_top] (6.2), s_top = 1 (convex) or φ_C = 1° (non-convex, semi-shock AC
(6.12)).  Every centred characteristic s ends on exactly one curve: shock BF/BD (6.8),
semi-shock DE (6.18) or shock CF/CE (6.6).  Every characteristic of the non-centred fan DEFD
(6.19) ends on the shock above it, EF (6.24).  φ is therefore evaluated by inverting the
characteristic through a point (closed forms for the cubic) and comparing ξ with the end of
that characteristic; all other points lie in one of the four uniform regions.

Besides the three structures of fig. 11, the construction covers a sub-case the paper does
not describe: for small ψ_A the semi-shock DE reaches the last fan characteristic (the
semi-shock AC itself) before C, at a point we call E.  A shock EC between φ = 1 above and the
non-centred fan below then carries the first large particles to the surface at C, followed
by a shock CF.  (For the cubic this happens when ψ_A/(1−ψ_A) < (2γ−1)³/(2^{10/3} γ).)
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize

from .._typing import FloatArray
from ..flux import CubicFlux, Flux, defined, vbisect
from .graded_fan import ClosedFormEF, FanShock, NonCentredFan, fan_shock

_TINY = 1e-12

__all__ = ["GradedGeometry", "phi_F_of", "xi_F_of", "structure_of", "f_top", "f_bot"]


def _div(num: float, den: FloatArray) -> FloatArray:
    """num/den with +inf where den = 0 (the end of a characteristic at infinity)."""
    den = np.asarray(den, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), np.inf)


def f_top(flux: Flux, s: ArrayLike) -> FloatArray:
    """F − sF′ (denominator of (6.6)); A s²(1+γ−2γs) for the cubic."""
    s = np.asarray(s, dtype=float)
    if isinstance(flux, CubicFlux):
        g = flux.gamma
        return flux.A * s * s * (1.0 + g - 2.0 * g * s)
    return flux.F(s) - s * flux.dF(s)


def f_bot(flux: Flux, s: ArrayLike) -> FloatArray:
    """F + (1−s)F′ (denominator of (6.8)); A (1−s)²(1−2γs) for the cubic."""
    s = np.asarray(s, dtype=float)
    if isinstance(flux, CubicFlux):
        g = flux.gamma
        return flux.A * (1.0 - s) ** 2 * (1.0 - 2.0 * g * s)
    return flux.F(s) + (1.0 - s) * flux.dF(s)


def _s_top(flux: Flux) -> float:
    return 1.0 if flux.convex else defined(flux.phi_crit, "phi_crit")


def phi_F_of(flux: Flux, psiA: FloatArray) -> FloatArray:
    """The fan concentration φ_F at which BF and CF meet: root of (6.9), vectorised in ψ_A."""
    psiA = np.asarray(psiA, dtype=float)
    top = _s_top(flux)

    def r(s: FloatArray) -> FloatArray:
        return (1.0 - psiA) * f_bot(flux, s) - psiA * f_top(flux, s)  # (6.9)

    return vbisect(r, np.zeros_like(psiA), np.full_like(psiA, top), xtol=1e-15)


def structure_of(flux: Flux, psiA: float) -> str:
    """The structure name for (flux, ψ_A): φ_F ≤ φ_D selects the shock structure."""
    if flux.convex:
        return "convex"
    if psiA >= 1.0:
        return "nonconvex-shock"
    if psiA <= 0.0:
        return "nonconvex-semi-shock"
    pD = defined(flux.phi_D, "phi_D")
    # compare through the sign of the (6.9) residual at φ_D (exact on the (6.26) curve)
    res = (1.0 - psiA) * float(f_bot(flux, pD)) - psiA * float(f_top(flux, pD))
    scale = float(f_bot(flux, pD)) + float(f_top(flux, pD))
    return "nonconvex-shock" if res <= 1e-13 * scale else "nonconvex-semi-shock"


def xi_F_of(flux: Flux, psiA: FloatArray, Sr: float) -> FloatArray:
    """Distance ξ_F to complete segregation, vectorised in ψ_A (6.10) and F of §6.2.

    Shock structures: (6.10) with φ_F of (6.9).  Semi-shock structure: F is where the φ = 1
    characteristic tangent to DE at D reaches ψ = 1 − ψ_A, ξ_F = ξ_D + (1−ψ_A−ψ_D)/(−S_r F′(1))
    (equal to (6.24) at φ = φ_D).  ψ_A = 0 and 1 give the one-sided limits 1/(−S_r F′(1))
    and 1/(S_r F′(0)).  ∞ when F′(1) = 0.
    """
    psiA = np.atleast_1d(np.asarray(psiA, dtype=float))
    d1 = -float(flux.dF(1.0))
    top = 1.0 / (Sr * float(flux.dF(0.0))) if (flux.convex or d1 > 0) else np.inf
    out = np.where(psiA >= 1.0, top, 0.0)
    out = np.where(psiA <= 0.0, 1.0 / (Sr * d1) if d1 > 0 else np.inf, out)
    inner = (psiA > 0.0) & (psiA < 1.0)
    if not inner.any():
        return out
    pa = psiA[inner]
    pf = phi_F_of(flux, pa)
    with np.errstate(divide="ignore", invalid="ignore"):
        xs = (1.0 - pa) / (Sr * f_top(flux, pf))  # (6.10a)
        if not flux.convex:
            pD = defined(flux.phi_D, "phi_D")
            semi = np.array([structure_of(flux, float(v)) == "nonconvex-semi-shock" for v in pa])
            fb = float(f_bot(flux, pD))
            xiD = pa / (Sr * fb)  # (6.14)
            psiD = pa - Sr * float(flux.dF(pD)) * xiD
            xsemi = xiD + (1.0 - pa - psiD) / (Sr * d1) if d1 > 0 else np.full_like(pa, np.inf)
            xs = np.where(semi, xsemi, xs)
    out[inner] = xs
    return out


class GradedGeometry:
    """All named points, end-of-characteristic maps and φ(ξ, ψ) for one (flux, ψ_A, S_r)."""

    def __init__(self, flux: Flux, psiA: float, Sr: float) -> None:
        self.flux, self.psiA, self.Sr = flux, float(psiA), float(Sr)
        f = flux
        self.structure = structure_of(f, self.psiA)
        self.s_top = _s_top(f)
        self.dF0 = float(f.dF(0.0))
        self.dFtop = float(f.dF(self.s_top))
        self.psi_F = 1.0 - self.psiA
        self.variant: str | None = None
        self.fan: NonCentredFan | None = None
        self.shocks: list[
            tuple[float, float, FanShock | ClosedFormEF]
        ] = []  # (s_lo, s_hi, shock) of DEFD
        pa, Sr = self.psiA, self.Sr
        self.xi_B = pa / (Sr * self.dF0)  # (6.3)
        self.xi_C_formula = (1.0 - pa) / (-Sr * self.dFtop)  # (6.4), (6.13)
        self.xi_C = self.xi_C_formula
        self.pts: dict[str, tuple[float, float]] = {"A": (0.0, pa)}
        self.phi_D = None if f.convex else defined(f.phi_D, "phi_D")
        self.phi_E: float | None = None
        #: ψ_A within 1e-12 of 0 or 1 is treated as the uniform limit (mass error < 1e-12)
        self.uniform = pa < _TINY or pa > 1.0 - _TINY
        if self.uniform:
            self._degenerate()
            return
        self.phi_F = float(phi_F_of(f, np.array(pa)))
        self.pts["B"] = (self.xi_B, 0.0)
        if self.structure != "nonconvex-semi-shock":
            pD = self.phi_D  # not None: a shock structure that is not convex
            if (
                self.structure == "nonconvex-shock"
                and pD is not None
                and abs(self.phi_F - pD) < 1e-12
            ):
                self.phi_F = pD  # exactly on the (6.26) curve: D = E = F
            self.s_split = self.phi_F
            self.xi_F = float(self.xi_cf(np.array(self.phi_F)))  # (6.10a)
            self.pts["C"] = (self.xi_C, 1.0)
            self.pts["F"] = (self.xi_F, self.psi_F)
            return
        self._semi_shock()

    # -- uniform limits ψ_A = 0, 1 ----------------------------------------------------
    def _degenerate(self) -> None:
        """ψ_A = 0 or 1: φ is uniform; ξ_F and φ_F are the one-sided limits ψ_A → 0, 1."""
        f, Sr = self.flux, self.Sr
        d1 = -float(f.dF(1.0))
        if self.psiA > 0.5:  # no small particles: lim ξ_F = lim ξ_B, φ_F → 0
            # (when F′(1) = 0 the approach ψ_A → 1 is through the semi-shock side: ∞)
            self.xi_F = 1.0 / (Sr * self.dF0) if (f.convex or d1 > 0) else math.inf
            self.phi_F = 0.0
            self.xi_B = None if self.psiA >= 1.0 else self.xi_F  # type: ignore[assignment]  # no B
            self.xi_C = (1.0 - self.psiA) / (-Sr * self.dFtop)
            self.pts["C"] = (self.xi_C, 1.0)
        else:  # no large particles: lim ξ_F = 1/(−S_r F′(1)), φ_F → 1
            self.xi_F = 1.0 / (Sr * d1) if d1 > 0 else math.inf
            self.phi_F = 1.0
            self.xi_B = self.psiA / (Sr * self.dF0)
            self.xi_C = None if self.psiA <= 0.0 else self.xi_F  # type: ignore[assignment]  # no C
            self.pts["B"] = (self.xi_B, 0.0)
        self.pts["F"] = (self.xi_F, self.psi_F)

    # -- the closed-form shocks of the centred fan (6.6), (6.8) -------------------------
    def xi_cf(self, s: FloatArray) -> FloatArray:
        """ξ where the centred characteristic s meets CF/CE (6.6a)."""
        return _div(1.0 - self.psiA, self.Sr * f_top(self.flux, s))

    def xi_bf(self, s: FloatArray) -> FloatArray:
        """ξ where the centred characteristic s meets BF/BD (6.8a)."""
        return _div(self.psiA, self.Sr * f_bot(self.flux, s))

    def on_char(self, s: FloatArray, xi: FloatArray) -> FloatArray:
        """ψ at ξ on the centred characteristic s (6.2)."""
        return self.psiA - self.Sr * self.flux.dF(s) * xi

    # -- the semi-shock structure ------------------------------------------------------
    def _semi_shock(self) -> None:
        f, pa, Sr = self.flux, self.psiA, self.Sr
        pD, pC = defined(self.phi_D, "phi_D"), self.s_top
        fan = self.fan = NonCentredFan(f, pa, Sr, pC)
        self.xi_D = float(fan.xi_D)
        self.psi_D = float(fan.psi_DE(pD))
        self.pts["D"] = (self.xi_D, self.psi_D)
        self.s_split = pD
        d1 = -float(f.dF(1.0))
        self.xi_F = self.xi_D + (1.0 - pa - self.psi_D) / (Sr * d1) if d1 > 0 else math.inf
        xi_cap = None if d1 > 0 else 1e4 * self.xi_C_formula

        def gap(s: float) -> float:
            return float(fan.xi_DE(np.array(s)) - self.xi_cf(np.array(s)))

        if gap(pC) >= 0.0:  # E on CE: the paper's structure, fig. 10(c)
            self.phi_E = float(optimize.brentq(gap, pD, pC, xtol=1e-15, rtol=1e-15))
            xiE = float(fan.xi_DE(np.array(self.phi_E)))
            self.pts["C"] = (self.xi_C, 1.0)
            self.pts["E"] = (xiE, float(fan.psi_DE(np.array(self.phi_E))))
            ef: FanShock | ClosedFormEF
            if self.fan.cubic:
                ef = ClosedFormEF(fan, self.phi_E, xiE)
            else:
                ef, _ = fan_shock(
                    fan,
                    0.0,
                    self.phi_E,
                    xiE,
                    pD + 1e-12 if d1 <= 0 else pD,
                    xi_cap=None if xi_cap is None else 10.0 * xiE,
                )
            self.shocks = [(pD, self.phi_E, ef)]
            self.s_cfan_split = self.phi_E
        else:  # DE meets the semi-shock AC first (not in the paper)
            self.variant = "DE meets AC"
            self.phi_E = pC
            xiE = float(fan.xi_DE(np.array(pC)))
            self.pts["E"] = (xiE, float(fan.psi_DE(np.array(pC))))
            s_end = pD + 1e-12 if d1 <= 0 else pD
            ec, sC = fan_shock(fan, 1.0, pC, xiE, s_end, psi_stop=1.0, xi_cap=xi_cap)
            xiC = float(ec.xi(sC))
            # ψ on (6.19) at ξ carries a rounding error ∝ ξ (ξ_C ~ 1/(1 − γ) near γ = 1)
            if abs(float(ec.psi(sC)) - 1.0) < 1e-9 * max(1.0, xiC):
                cap2 = None if xi_cap is None else 10.0 * xiC  # F at infinity: draw range
                cf, _ = fan_shock(fan, 0.0, sC, xiC, s_end, xi_cap=cap2)
                self.shocks = [(pD, sC, cf), (sC, pC, ec)]
            else:  # F′(1) = 0 and tiny ψ_A: EC never reaches the surface
                xiC = math.inf
                self.shocks = [(pD, pC, ec)]
            self.xi_C = xiC
            self.pts["C"] = (xiC, 1.0)
            self.s_cfan_split = pC
        self.pts["F"] = (self.xi_F, self.psi_F)
        self.psi_fan_max = max(self.pts["E"][1], self.pts["C"][1] if self.variant else 0.0)

    # -- the centred fan (6.2) ---------------------------------------------------------------
    def fan_inverse(self, slope: FloatArray) -> FloatArray:
        """φ ∈ [0, s_top] with F′(φ) = slope (clipped): closed form for the cubic; otherwise a
        monotone table lookup polished by three Newton steps (F″ < 0 on [0, s_top))."""
        f = self.flux
        if isinstance(f, CubicFlux):
            return f.dF_inverse(slope)
        if not hasattr(self, "_inv_tab"):
            t = np.linspace(0.0, self.s_top, 4001)
            self._inv_tab = (t[::-1], f.dF(t)[::-1])
        t, d = self._inv_tab
        q = np.clip(slope, d[0], d[-1])
        s = np.interp(q, d, t)
        for _ in range(3):
            d2 = f.d2F(s)
            ok = d2 < -1e-12
            s = np.where(ok, s - (f.dF(s) - q) / np.where(ok, d2, -1.0), s)
            s = np.clip(s, 0.0, self.s_top)
        return s

    # -- ends of characteristics ---------------------------------------------------------
    def end_centred(self, s: FloatArray) -> FloatArray:
        """ξ at which the centred characteristic s ends (each branch on its own subset)."""
        out = np.empty_like(s)
        lower = s <= self.s_split
        out[lower] = self.xi_bf(s[lower])
        upper = ~lower
        if self.fan is not None:
            mid = upper & (s <= self.s_cfan_split)
            out[mid] = self.fan.xi_DE(s[mid])
            upper &= ~mid
        out[upper] = self.xi_cf(s[upper])
        return out

    def end_noncentred(self, s: FloatArray) -> FloatArray:
        """ξ at which the non-centred characteristic s ends (on EF, or EC/CF)."""
        out = np.full_like(s, -np.inf)
        for lo, hi, sh in self.shocks:
            m = (s >= lo) & (s <= hi)
            out = np.where(m, sh.xi(s), out)
        return out

    # -- φ(ξ, ψ) ---------------------------------------------------------------------------
    def _fan_bounds(self) -> tuple[float, float]:
        """(ξ beyond which no centred characteristic reaches, ξ_D or ∞), cached per geometry.

        The ends of the centred characteristics lie on BF/BD, DE and CF/CE, all at ξ ≤ ξ_F
        (ξ ≤ ξ_E in the semi-shock structure); the bound is their sampled maximum with the
        named end points, widened by 1e-9 relative so that it only ever admits extra points.
        """
        if not hasattr(self, "_bounds"):
            s = np.linspace(0.0, self.s_top, 4097)
            with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
                ends = self.end_centred(s)
            cands = [float(np.max(ends))]
            cands += [self.pts[k][0] for k in ("B", "E", "F") if k in self.pts]
            if self.structure == "nonconvex-semi-shock":
                cands.remove(self.xi_F)
            hi = max(cands)
            hi = hi * (1.0 + 1e-9) if math.isfinite(hi) else math.inf
            self._bounds = (hi, self.xi_D if self.fan is not None else math.inf)
        return self._bounds

    def phi(self, xi: FloatArray, psi: FloatArray) -> FloatArray:
        """φ(ξ, ψ), vectorised over broadcastable arrays: region masks plus inverses.

        Each point is classified by the centred characteristic through it (6.2) and, in the
        semi-shock structure, by the non-centred one (6.19).  The region masks are formed by
        broadcasting (a raster ξ[None, :], ψ[:, None] costs one comparison per point, the
        linear boundaries are evaluated once per row or column), and the inverses run only on
        the points gathered from the regions that can lie in a fan.
        """
        f, pa, Sr = self.flux, self.psiA, self.Sr
        x = np.asarray(xi, dtype=float)
        p = np.asarray(psi, dtype=float)
        shape = np.broadcast_shapes(x.shape, p.shape)
        if self.uniform:
            return np.full(shape, 1.0 if pa < 0.5 else 0.0)
        # uniform regions: the initial triangles, then the final layers split at ψ_F
        out = np.where((p > self.psi_F) & (x >= self.xi_C), 0.0, 1.0)
        flat = out.reshape(-1)  # a view: out is a fresh contiguous array
        bx, bp = np.broadcast_to(x, out.shape), np.broadcast_to(p, out.shape)

        def gather(mask: NDArray[np.bool_]) -> tuple[NDArray[np.intp], FloatArray, FloatArray]:
            # boolean indexing of the broadcast views reads the compact factors directly
            return np.flatnonzero(mask), bx[mask], bp[mask]

        below0 = p < pa - Sr * self.dF0 * x  # below the φ = 0 characteristic AB
        above1 = p >= pa - Sr * self.dFtop * x  # above AC (fan edge or semi-shock)
        out[below0] = 0.0
        out[above1 & ~below0 & (x <= self.xi_C_formula)] = 1.0
        x_cen, x_nc = self._fan_bounds()
        xpos = x > 0.0
        open_fan = ~(below0 | above1)
        idx, xr, pr = gather(open_fan & xpos & (x <= x_cen))
        # centred fan (6.2): F′(φ) = (ψ_A − ψ)/(S_r ξ), up to the end of its characteristic
        s = self.fan_inverse((pa - pr) / (Sr * xr))
        inc = xr <= self.end_centred(s)
        flat[idx[inc]] = s[inc]
        if self.fan is not None:  # non-centred fan DEFD (6.19)
            d1 = -float(f.dF(1.0))
            # candidates: beyond the end of their centred characteristic (or beyond x_cen),
            # or (sub-case) above the line of AC beyond E
            cand = open_fan & xpos
            if self.variant is not None:
                cand |= above1 & (x > self.pts["E"][0])
            cand &= (x >= x_nc) & (x <= self.xi_F) & (p <= self.psi_fan_max)
            cand &= p >= self.psi_D + Sr * d1 * (x - self.xi_D)  # above DF
            cand.reshape(-1)[idx[inc]] = False  # already in the centred fan
            ci, xc, pc = gather(cand)
            if ci.size:
                sn = self.fan.invert(xc, pc, self.s_cfan_split)
                ok = np.isfinite(sn)
                sv = np.where(ok, sn, self.phi_D)
                ok &= xc <= self.end_noncentred(sv)
                flat[ci[ok]] = self.fan.p(sv[ok])
        return out.reshape(shape)
