"""The path machinery: each piece of a particle path in closed or implicit form.

Gajjar et al. (2016), J. Fluid Mech. 794 (part 4 of the reference), §3.  Used by
:mod:`segcore.waves.paths` (see its docstring for the formulas); one class per wave caches the
flux combinations and, for a non-cubic lens-tail, the tabulated tail integral H.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
from scipy import integrate, interpolate

from .._typing import FloatArray
from ..flux import CubicFlux
from .breaking import BreakingWaveSolution
from .lens import LensStructure
from .lens_tail import LensTailStructure

__all__ = ["Piece", "PathMachinery", "machinery", "SPECIES"]

FloatLike = float | FloatArray  # a concentration/position, scalar or array
SPECIES = ("large", "small")


# -------------------------------------------------------------------------------------
# pieces of a path
# -------------------------------------------------------------------------------------


@dataclass
class Piece:
    region: str  # "lens" | "tail" | "outside"
    xi: FloatArray
    psi: FloatArray
    upper: bool
    phi: FloatArray


class PathMachinery:
    """Closed-form/implicit path machinery for one wave (cached on the solution)."""

    def __init__(self, sol: BreakingWaveSolution) -> None:
        self.sol = sol
        if sol.struct is None:
            raise ValueError(
                "sol: a breaking-wave solution with its structure (sol.struct) is required"
            )
        self.st: LensStructure = sol.struct
        self.fr = sol.frame
        self.f = sol.flux
        self.tail = isinstance(self.st, LensTailStructure)
        self.cubic = isinstance(self.f, CubicFlux)
        if self.tail and not self.cubic:
            self._tabulate_H()

    @property
    def lt(self) -> LensTailStructure:
        """The structure as a lens-tail (the tail's curves exist only there)."""
        if not isinstance(self.st, LensTailStructure):
            raise ValueError(f"sol: the tail curves need a lens-tail structure, not {self.st.name}")
        return self.st

    # -- flux combinations -----------------------------------------------------------
    def G(self, species: str, p: FloatLike) -> FloatArray:
        """F + (1−φ)F′ (large) or F − φF′ (small): the invariant factor in the fans."""
        F, dF = self.f.F(p), self.f.dF(p)
        return F + (1.0 - p) * dF if species == "large" else F - p * dF

    def v(self, species: str, p: FloatLike) -> FloatArray:
        """Path slope dψ/dξ = ŵ (3.3)."""
        return self.f.w_large(p) if species == "large" else self.f.w_small(p)

    # -- the tail: H(c) ----------------------------------------------------------------
    def H(self, species: str, c: FloatLike) -> FloatArray:
        """The integral H of (G ξ)′ in the tail, relative to ξ_C ((3.20b), (3.28b))."""
        c = np.asarray(c, dtype=float)
        if self.cubic:
            g = self.f.gamma
            base = (
                self.st.psi_R * g * np.cbrt(4.0 / (2 * g - 1)) / np.cbrt((3 * g * c - (1 + g)) ** 2)
            )
            if species == "small":
                return base * c  # g₂ (3.20b)
            # g₄ (3.28b) goes with g₃ = −(F + (1−φ°)F′): flip both signs
            return -base * (1.0 - c)
        return self._H_spline[species](c)

    def Gt(self, species: str, c: FloatLike) -> FloatArray:
        """G of the image concentration φ°(c) (g₁ (3.20a), −g₃ (3.28a) for the cubic)."""
        return self.G(species, self.lt.phio(np.asarray(c, dtype=float)))

    def _tabulate_H(self, n: int = 1601) -> None:
        st = self.st
        c = np.linspace(self.lt.phi_E, st.phi_R, n)
        q = self.lt.phio(c)
        X = self.lt.xi_FA(c) - st.xi_C
        Xp = self.lt.dxi_FA(c)
        self._H_spline = {}
        for sp in SPECIES:
            Gc = self.Gt(sp, c)
            dG = np.gradient(Gc, c, edge_order=2)
            kappa = (1.0 - q) if sp == "large" else -q
            integrand = dG * X + kappa * self.f.dF(q) * Xp
            Hc = integrate.cumulative_simpson(integrand, x=c, initial=0.0)
            self._H_spline[sp] = interpolate.CubicSpline(c, Hc)

    def tail_xi(self, species: str, K: float, c: FloatLike) -> FloatArray:
        """ξ(c) = ξ_C + (K + H(c))/G(c) on a tail path with constant K."""
        return self.st.xi_C + (K + self.H(species, c)) / self.Gt(species, c)

    def tail_psi(self, c: FloatLike, xi: FloatLike) -> FloatArray:
        """ψ on the tail characteristic c through ξ ((2.27) = (2.30))."""
        st, c = self.st, np.asarray(c, dtype=float)
        return st.psi_R - self.f.dF(self.lt.phio(c)) * (
            np.asarray(xi, dtype=float) - self.lt.xi_FA(c)
        )

    def tail_K(self, species: str, c0: float, xi0: float) -> float:
        return float(self.Gt(species, c0) * (xi0 - self.st.xi_C) - self.H(species, c0))

    # -- root helpers -------------------------------------------------------------------
    @staticmethod
    def first_root(fun, a: float, b: float, n: int = 64) -> float | None:
        """The first sign change of ``fun`` from ``a`` towards ``b``.

        A vectorised coarse scan brackets it, a vectorised fine scan narrows the bracket to
        ~1e-4 of the range, and Illinois steps polish it to ~1e-15 (a few scalar calls).
        """
        t = np.linspace(a, b, n)
        for level in range(2):
            with np.errstate(all="ignore"):
                v = np.asarray(fun(t), dtype=float)
            s = np.sign(v)
            if s[0] == 0:
                return float(t[0])
            ok = np.isfinite(v[1:]) & np.isfinite(v[:-1])
            idx = np.nonzero((s[1:] * s[:-1] <= 0) & ok)[0]
            if idx.size == 0:
                return None
            j = int(idx[0])
            if s[j + 1] == 0:
                return float(t[j + 1])
            lo, hi, flo, fhi = float(t[j]), float(t[j + 1]), float(v[j]), float(v[j + 1])
            if level == 0:
                t = np.linspace(lo, hi, 48)
        for _ in range(40):  # Illinois regula falsi on the fine bracket
            x = hi - fhi * (hi - lo) / (fhi - flo)
            fx = float(fun(np.asarray(x)))
            if fx == 0.0 or abs(hi - lo) < 1e-15 * (1.0 + abs(x)):
                return x
            if (fx > 0) == (fhi > 0):
                flo *= 0.5
            else:
                lo, flo = hi, fhi
            hi, fhi = x, fx
            if abs(hi - lo) < 4e-16 * (1.0 + abs(x)):
                break
        return hi

    def fan_exit(
        self, species: str, X: float, K: float, p0: float, p1: float, shock, start: bool = True
    ) -> float | None:
        """Where a fan path ξ − X = K/G(φ) leaving φ = p0 towards p1 meets ``shock(φ)``.

        Solved as K − G(φ)(ξ_shock(φ) − X) = 0, which stays finite where G → 0 (φ_M, 1 or 0,
        where the path would run off to infinity); the start point itself is excluded when
        ``start``.  Returns None if the path does not meet it in the range.
        """

        def h(p):
            return K - self.G(species, p) * (shock(p) - X)

        a = p0 + 1e-7 * (p1 - p0) if start else p0  # not the shock it started on
        return self.first_root(h, a, p1, n=48)

    # -- building blocks ----------------------------------------------------------------
    def fan_piece(
        self, species: str, X: float, K: float, p0: float, p1: float, upper: bool, n: int
    ) -> Piece:
        """Path through a centred fan about X: ξ − X = K/G(φ), φ from p0 to p1."""
        p = np.linspace(p0, p1, n)
        xi = X + K / self.G(species, p)
        psi = self.st.psi_R - self.f.dF(p) * (xi - X)
        return Piece("lens", xi, psi, upper, p)

    def tail_piece(
        self, species: str, K: float, c0: float, c1: float, upper: bool, n: int
    ) -> Piece:
        c = np.linspace(c0, c1, n)
        xi = self.tail_xi(species, K, c)
        return Piece("tail", xi, self.tail_psi(c, xi), upper, self.lt.phio(c))

    # -- the paths ----------------------------------------------------------------------
    def small(self, psi_e: float, n: int, xi_s: float | None = None) -> list[Piece]:
        """Pieces of a small path entering at ψ_e (start line ξ_s, None = upstream of F)."""
        st, f = self.st, self.f
        pR = st.psi_R
        pieces: list[Piece] = []
        if not self.tail:
            top = st.phi_top
            xi_in = st.xi_A - (psi_e - pR) / float(f.dF(top))  # (3.4) / (3.14)
            K = (xi_in - st.xi_A) * float(self.G("small", top))
            pieces.append(self.fan_piece("small", st.xi_A, K, top, st.phi_R, True, n))  # (3.5)
            return pieces + self._small_lower_fan(float(pieces[-1].xi[-1]), n)
        if psi_e >= self.lt.psi_G:  # enter across GB (3.15)
            if self.lt.degenerate:  # GB is the φ_R°° ray from A, as AB in (3.14)
                pg = self.lt.phi_G
                xi_in = st.xi_A - (psi_e - pR) / float(f.dF(pg))
            else:
                root = self.first_root(
                    lambda p: self._psi_GB(p) - psi_e, self.lt.phi_B, self.lt.phi_G
                )
                pg = self.lt.phi_G if root is None else root
                xi_in = float(self.lt.xi_GB(np.asarray(pg)))
            K = (xi_in - st.xi_A) * float(self.G("small", pg))
            pieces.append(self.fan_piece("small", st.xi_A, K, pg, st.phi_R, True, n))
            return pieces + self._small_lower_fan(float(pieces[-1].xi[-1]), n, xi_s)
        c0 = self.tail_start(psi_e, xi_s)
        if c0 is None:  # enter the compression wave across FG (3.21)
            if float(f.dF(1.0)) == 0.0:  # γ = 1: no FG at finite ξ
                raise ValueError(
                    "x_start must be a finite x < x_A (inside the unbounded tail) at gamma = 1"
                )
            xi_in = self.lt.xi_F + (pR - psi_e) / float(f.dF(1.0))
            c0 = self.lt.phi_E
            K = self.tail_K("small", self.lt.phi_E, xi_in)
        else:  # the start line itself lies in the tail: start on the characteristic c0
            if xi_s is None:  # tail_start gives a c0 only for a start line ξ_s
                raise ValueError("x_start: a start line is required inside the tail")
            K = self.tail_K("small", c0, xi_s)
        c_ag = self.first_root(
            lambda c: self.tail_xi("small", K, c) - self.lt.xi_AG_left(self.lt.phio(c)),
            c0 + 1e-14,
            st.phi_R,
        )
        c_fa = self.first_root(
            lambda c: self.tail_xi("small", K, c) - self.lt.xi_FA(c), c0 + 1e-14, st.phi_R
        )
        if c_ag is not None and (c_fa is None or c_ag <= c_fa):  # (3.23) then across AG
            pieces.append(self.tail_piece("small", K, c0, c_ag, True, n))
            xi_ag = float(pieces[-1].xi[-1])
            r = float(self.lt.ag_right_of_left(self.lt.phio(c_ag)))
            Ka = (xi_ag - st.xi_A) * float(self.G("small", r))
            pieces.append(self.fan_piece("small", st.xi_A, Ka, r, st.phi_R, True, n))
            return pieces + self._small_lower_fan(float(pieces[-1].xi[-1]), n, xi_s)
        c_fa = st.phi_R if c_fa is None else c_fa
        pieces.append(self.tail_piece("small", K, c0, c_fa, True, n))  # (3.23)
        pieces.append(self.tail_piece("small", K, c_fa, c0, False, n))  # (3.19), retraced
        return pieces

    def tail_start(self, psi_e: float, xi_s: float | None) -> float | None:
        """The tail characteristic c through the start point (ξ_s, ψ_e) on the upper branch.

        None when the start line is upstream of F, or the point lies above FG (pure small
        phase: the particle then enters the tail across FG, (3.21)).  At γ = 1 (F′(1) = 0,
        ξ_F = −∞) every finite start line with ξ_s < ξ_A is inside the tail.
        """
        st = self.st
        if xi_s is None or not self.tail or not (self.lt.xi_F < xi_s < st.xi_A):
            return None
        c_hi = self.root_towards_E(lambda c: self.lt.xi_FA(c) - xi_s, st.phi_R)  # FA at ξ_s
        if c_hi is None:
            return None
        return self.root_towards_E(lambda c: self.tail_psi(c, xi_s) - psi_e, c_hi)

    def root_towards_E(self, fun, c0: float) -> float | None:
        """First root of ``fun(c)`` from c0 towards φ_E, scanned in log(c − φ_E).

        Near φ_E the tail reaches far upstream (ξ_FA → ξ_F, = −∞ at γ = 1), so a uniform scan
        in c would miss roots there; in u = log(c − φ_E) the scan resolves them down to
        c − φ_E = 1e-15 (c − φ_E).
        """
        pE = self.lt.phi_E
        d0 = c0 - pE
        if not d0 > 0:
            return None
        u = self.first_root(lambda u: fun(pE + np.exp(u)), np.log(d0), np.log(d0) - 34.5, n=96)
        return None if u is None else float(pE + np.exp(u))

    def tail_end(self, species: str, K: float, c0: float, c1: float, xi_s: float | None) -> float:
        """Where the tail path K, running from c0 towards c1 = φ_E, reaches the start line ξ_s."""
        if xi_s is None or not (self.lt.xi_F < xi_s):
            return c1
        c = self.root_towards_E(lambda c: self.tail_xi(species, K, c) - xi_s, c0)
        return c1 if c is None else c

    def _psi_GB(self, p: FloatArray) -> FloatArray:
        st = self.st
        return st.psi_upper_fan(p, self.lt.xi_GB(p))

    def _small_lower_fan(self, xi_ac: float, n: int, xi_s: float | None = None) -> list[Piece]:
        """From AC through the C-fan to DA/DE, or EA and the lower tail (3.7)–(3.8), (3.16)."""
        st = self.st
        K = (xi_ac - st.xi_C) * st.F_R
        if self.tail:
            pe = self.first_root(
                lambda p: K - self.G("small", p) * (self.lt.xi_EA(p) - st.xi_C),
                st.phi_R,
                self.lt.phi_E,
            )
            if (
                pe is not None and pe > self.lt.phi_E
            ):  # across the semi-shock EA into EAFE, out across EF
                fan = self.fan_piece("small", st.xi_C, K, st.phi_R, pe, False, n)
                Kt = self.tail_K("small", pe, float(fan.xi[-1]))
                ce = self.tail_end("small", Kt, pe, self.lt.phi_E, xi_s)  # EF, or the start line
                return [fan, self.tail_piece("small", Kt, pe, ce, False, n)]
            lo = self.lt.phi_E
        else:
            lo = st.phi_R
        pd = self.fan_exit("small", st.xi_C, K, lo, 0.0, st.xi_DA, start=False) if lo > 0 else 0.0
        pd = 0.0 if pd is None else pd
        if self.tail and pd >= lo:  # (exactly through E)
            pd = lo
        return [self.fan_piece("small", st.xi_C, K, st.phi_R, pd, False, n)]

    def large(self, psi_e: float, n: int) -> list[Piece]:
        st = self.st
        pR = st.psi_R
        K = pR - psi_e  # (3.9)–(3.10): (ξ_in − ξ_C) F′(0)
        pieces: list[Piece] = []
        pe = None
        if self.tail:
            pe = self.first_root(
                lambda p: K - self.G("large", p) * (self.lt.xi_EA(p) - st.xi_C),
                self.lt.phi_E,
                st.phi_R,
            )
            if pe is not None and pe >= st.phi_R - 1e-15:
                pe = None
        if pe is None:  # through the lens only: (3.11), (3.13)/(3.25)
            pieces.append(self.fan_piece("large", st.xi_C, K, 0.0, st.phi_R, False, n))
            xi_ac = float(pieces[-1].xi[-1])
            Ka = (xi_ac - st.xi_A) * st.F_R
            return pieces + self._large_upper_fan(Ka, st.phi_R, n)
        pieces.append(self.fan_piece("large", st.xi_C, K, 0.0, pe, False, n))
        Kt = self.tail_K("large", pe, float(pieces[-1].xi[-1]))  # (3.27)
        c_fa = self.root_towards_E(lambda c: self.tail_xi("large", Kt, c) - self.lt.xi_FA(c), pe)
        c_fa = self.lt.phi_E if c_fa is None else c_fa
        pieces.append(self.tail_piece("large", Kt, pe, c_fa, False, n))
        c_ag = self.first_root(  # (3.30), retraced in the upper domain up to AG
            lambda c: self.tail_xi("large", Kt, c) - self.lt.xi_AG_left(self.lt.phio(c)),
            c_fa,
            st.phi_R,
        )
        c_ag = st.phi_R if c_ag is None else c_ag
        pieces.append(self.tail_piece("large", Kt, c_fa, c_ag, True, n))
        xi_ag = float(pieces[-1].xi[-1])
        r = float(self.lt.ag_right_of_left(self.lt.phio(c_ag)))
        Ka = (xi_ag - st.xi_A) * float(self.G("large", r))  # (3.31)
        return pieces + self._large_upper_fan(Ka, r, n)

    def _large_upper_fan(self, Ka: float, p0: float, n: int) -> list[Piece]:
        """Through the A-fan until the shock BC (or GB) (3.12)–(3.13)."""
        st = self.st
        # the path runs towards φ_M (= 1° where F + (1−φ)F′ = 0; 1 for a convex flux)
        pm = 1.0 if st.convex else float(self.f.phi_crit)
        if not self.tail:
            # from AC (no shock there): a path beside z_R meets BC within ~(z − z_R)² of p0,
            # so the start ray is not excluded
            pb = self.fan_exit("large", st.xi_A, Ka, p0, pm, st.xi_BC, start=False)
            pb = pm if pb is None else pb
            return [self.fan_piece("large", st.xi_A, Ka, p0, pb, True, n)]
        # the rays end on BC (φ ≤ φ_B), GB (φ_B..φ_G) or AG (φ ≥ φ_G): scan each range with its
        # own shock, in the order the path meets them
        bounds = sorted(
            {p0, pm, *(b for b in (self.lt.phi_B, self.lt.phi_G) if min(p0, pm) < b < max(p0, pm))},
            reverse=p0 > pm,
        )
        pb = pm
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            mid = 0.5 * (a + b)
            shock = (
                st.xi_BC
                if mid <= self.lt.phi_B
                else (self.lt.xi_GB if mid <= self.lt.phi_G else self.lt.xi_AG_right)
            )
            # exclude the start ray only if the path starts on AG (not from AC at φ_R)
            r = self.fan_exit("large", st.xi_A, Ka, a, b, shock, start=(a == p0 and p0 != st.phi_R))
            if r is not None:
                pb = r
                break
        return [self.fan_piece("large", st.xi_A, Ka, p0, pb, True, n)]


#: The path machinery of each wave, built once (kept outside the immutable solution).
_MACHINERY: weakref.WeakKeyDictionary[BreakingWaveSolution, PathMachinery] = (
    weakref.WeakKeyDictionary()
)


def machinery(sol: BreakingWaveSolution) -> PathMachinery:
    m = _MACHINERY.get(sol)
    if m is None:
        m = _MACHINERY.setdefault(sol, PathMachinery(sol))
    return m
