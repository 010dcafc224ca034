"""Particle paths and recirculation times through a breaking size-segregation wave.

Gajjar et al. (2016), J. Fluid Mech. 794 (part 4 of the reference), §3.  The particle
paths (3.3), dψ/dξ = F/(1−φ) (large) and −F/φ (small), are combined with each family of
characteristics by the chain rule, as in (2.12)–(2.14):

- centred fans about C (lower) and A (upper): (F + (1−φ)F′)(ξ − X) (large) or
  (F − φF′)(ξ − X) (small) is constant along a path, (3.5), (3.8), (3.10), (3.13), (3.15),
  (3.16), (3.25), (3.31);
- the tail EAFE/FGAF, whose characteristics of concentration φ° are parametrised by the
  semi-shock concentration c ∈ [φ_E, φ_R]: (G ξ)′ = G′ ξ_FA + κ F′(φ°) ξ_FA′ with
  G = F(φ°) − φ° F′(φ°), κ = −φ° (small) or G = F + (1−φ°)F′, κ = 1 − φ° (large), so
  ξ = ξ_C + (G(c₀)(ξ₀ − ξ_C) + H(c) − H(c₀))/G(c) — (3.19), (3.23), (3.27), (3.30), with the
  closed forms g₁…g₄ (3.20), (3.28) for the cubic and a quadrature of H otherwise.

The characteristics of EAFE and FGAF are the same lines in (ξ, ψ), so a path that crosses the
no-mean-flow line FA retraces its curve in (ξ, ψ) on the other branch of ψ(z).
Outside the wave the particles move horizontally (their species' pure phase).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import integrate, interpolate

from ..flux import CubicFlux
from .breaking import BreakingWaveSolution
from .lens_tail import LensTailStructure

__all__ = [
    "ParticlePath",
    "particle_path",
    "particle_paths",
    "recirculation_times",
    "critical_heights",
    "entry_range",
    "default_x_start",
]

FloatArray = NDArray[np.float64]
SPECIES = ("large", "small")


@dataclass
class ParticlePath:
    """One particle path in the wave frame.

    Attributes
    ----------
    species : str
        ``"large"`` or ``"small"``.
    z_enter, z_exit : float
        Physical entry and exit heights.
    psi_enter, psi_exit : float
        The same in ψ.
    recirculation_time : float
        Non-dimensional time t (2.1a) from the start line back to it.
    regions : list of str
        Parts visited in order (``"lens"``, ``"tail"``).
    x, z : ndarray
        The path in physical coordinates, from the start line back to it.
    xi, psi, upper : ndarray
        The same in (ξ, ψ) with the domain flag.
    """

    species: str
    z_enter: float
    z_exit: float
    psi_enter: float
    psi_exit: float
    recirculation_time: float
    regions: list[str]
    x: FloatArray
    z: FloatArray
    xi: FloatArray = field(repr=False, default_factory=lambda: np.empty(0))
    psi: FloatArray = field(repr=False, default_factory=lambda: np.empty(0))
    upper: NDArray[np.bool_] = field(repr=False, default_factory=lambda: np.empty(0, bool))
    x_start: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (the CLI's ``paths`` entries)."""
        return {
            "z_enter": self.z_enter,
            "z_exit": self.z_exit,
            "psi_enter": self.psi_enter,
            "psi_exit": self.psi_exit,
            "recirculation_time": self.recirculation_time,
            "regions": list(self.regions),
            "x": self.x,
            "z": self.z,
        }


# -------------------------------------------------------------------------------------
# pieces of a path
# -------------------------------------------------------------------------------------


@dataclass
class _Piece:
    region: str  # "lens" | "tail" | "outside"
    xi: FloatArray
    psi: FloatArray
    upper: bool
    phi: FloatArray


class _Paths:
    """Closed-form/implicit path machinery for one wave (cached on the solution)."""

    def __init__(self, sol: BreakingWaveSolution) -> None:
        self.sol = sol
        self.st = sol.struct
        self.fr = sol.frame
        self.f = sol.flux
        self.tail = isinstance(self.st, LensTailStructure)
        self.cubic = isinstance(self.f, CubicFlux)
        if self.tail and not self.cubic:
            self._tabulate_H()

    # -- flux combinations -----------------------------------------------------------
    def G(self, species: str, p: FloatArray) -> FloatArray:
        """F + (1−φ)F′ (large) or F − φF′ (small): the invariant factor in the fans."""
        F, dF = self.f.F(p), self.f.dF(p)
        return F + (1.0 - p) * dF if species == "large" else F - p * dF

    def v(self, species: str, p: FloatArray) -> FloatArray:
        """Path slope dψ/dξ = ŵ (3.3)."""
        return self.f.w_large(p) if species == "large" else self.f.w_small(p)

    # -- the tail: H(c) ----------------------------------------------------------------
    def H(self, species: str, c: FloatArray) -> FloatArray:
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

    def Gt(self, species: str, c: FloatArray) -> FloatArray:
        """G of the image concentration φ°(c) (g₁ (3.20a), −g₃ (3.28a) for the cubic)."""
        return self.G(species, self.st.phio(np.asarray(c, dtype=float)))

    def _tabulate_H(self, n: int = 1601) -> None:
        st = self.st
        c = np.linspace(st.phi_E, st.phi_R, n)
        q = st.phio(c)
        X = st.xi_FA(c) - st.xi_C
        Xp = st.dxi_FA(c)
        self._H_spline = {}
        for sp in SPECIES:
            Gc = self.Gt(sp, c)
            dG = np.gradient(Gc, c, edge_order=2)
            kappa = (1.0 - q) if sp == "large" else -q
            integrand = dG * X + kappa * self.f.dF(q) * Xp
            Hc = integrate.cumulative_simpson(integrand, x=c, initial=0.0)
            self._H_spline[sp] = interpolate.CubicSpline(c, Hc)

    def tail_xi(self, species: str, K: float, c: FloatArray) -> FloatArray:
        """ξ(c) = ξ_C + (K + H(c))/G(c) on a tail path with constant K."""
        return self.st.xi_C + (K + self.H(species, c)) / self.Gt(species, c)

    def tail_psi(self, c: FloatArray, xi: FloatArray) -> FloatArray:
        """ψ on the tail characteristic c through ξ ((2.27) = (2.30))."""
        st = self.st
        return st.psi_R - self.f.dF(st.phio(c)) * (xi - st.xi_FA(c))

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
        """Where a fan path ξ − X = K/G(φ) leaving φ = p0 towards p1 meets ``shock``(φ).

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
    ) -> _Piece:
        """Path through a centred fan about X: ξ − X = K/G(φ), φ from p0 to p1."""
        p = np.linspace(p0, p1, n)
        xi = X + K / self.G(species, p)
        psi = self.st.psi_R - self.f.dF(p) * (xi - X)
        return _Piece("lens", xi, psi, upper, p)

    def tail_piece(
        self, species: str, K: float, c0: float, c1: float, upper: bool, n: int
    ) -> _Piece:
        c = np.linspace(c0, c1, n)
        xi = self.tail_xi(species, K, c)
        return _Piece("tail", xi, self.tail_psi(c, xi), upper, self.st.phio(c))

    # -- the paths ----------------------------------------------------------------------
    def small(self, psi_e: float, n: int) -> list[_Piece]:
        st, f = self.st, self.f
        pR = st.psi_R
        pieces: list[_Piece] = []
        if not self.tail:
            top = st.phi_top
            xi_in = st.xi_A - (psi_e - pR) / float(f.dF(top))  # (3.4) / (3.14)
            K = (xi_in - st.xi_A) * float(self.G("small", top))
            pieces.append(self.fan_piece("small", st.xi_A, K, top, st.phi_R, True, n))  # (3.5)
            return pieces + self._small_lower_fan(float(pieces[-1].xi[-1]), n)
        if psi_e >= st.psi_G:  # enter across GB (3.15)
            if st.degenerate:  # GB is the φ_R°° ray from A, as AB in (3.14)
                pg = st.phi_G
                xi_in = st.xi_A - (psi_e - pR) / float(f.dF(pg))
            else:
                pg = self.first_root(lambda p: self._psi_GB(p) - psi_e, st.phi_B, st.phi_G)
                pg = st.phi_G if pg is None else pg
                xi_in = float(st.xi_GB(np.asarray(pg)))
            K = (xi_in - st.xi_A) * float(self.G("small", pg))
            pieces.append(self.fan_piece("small", st.xi_A, K, pg, st.phi_R, True, n))
            return pieces + self._small_lower_fan(float(pieces[-1].xi[-1]), n)
        # enter the compression wave across FG (3.21)
        xi_in = st.xi_F + (pR - psi_e) / float(f.dF(1.0))
        K = self.tail_K("small", st.phi_E, xi_in)
        c_ag = self.first_root(
            lambda c: self.tail_xi("small", K, c) - st.xi_AG_left(st.phio(c)),
            st.phi_E + 1e-14,
            st.phi_R,
        )
        c_fa = self.first_root(
            lambda c: self.tail_xi("small", K, c) - st.xi_FA(c), st.phi_E + 1e-14, st.phi_R
        )
        if c_ag is not None and (c_fa is None or c_ag <= c_fa):  # (3.23) then across AG
            pieces.append(self.tail_piece("small", K, st.phi_E, c_ag, True, n))
            xi_ag = float(pieces[-1].xi[-1])
            r = float(st.ag_right_of_left(st.phio(c_ag)))
            Ka = (xi_ag - st.xi_A) * float(self.G("small", r))
            pieces.append(self.fan_piece("small", st.xi_A, Ka, r, st.phi_R, True, n))
            return pieces + self._small_lower_fan(float(pieces[-1].xi[-1]), n)
        c_fa = st.phi_R if c_fa is None else c_fa
        pieces.append(self.tail_piece("small", K, st.phi_E, c_fa, True, n))  # (3.23)
        pieces.append(self.tail_piece("small", K, c_fa, st.phi_E, False, n))  # (3.19), retraced
        return pieces

    def _psi_GB(self, p: FloatArray) -> FloatArray:
        st = self.st
        return st.psi_upper_fan(p, st.xi_GB(p))

    def _small_lower_fan(self, xi_ac: float, n: int) -> list[_Piece]:
        """From AC through the C-fan to DA/DE, or EA and the lower tail (3.7)–(3.8), (3.16)."""
        st = self.st
        K = (xi_ac - st.xi_C) * st.F_R
        if self.tail:
            pe = self.first_root(
                lambda p: K - self.G("small", p) * (st.xi_EA(p) - st.xi_C), st.phi_R, st.phi_E
            )
            if (
                pe is not None and pe > st.phi_E
            ):  # across the semi-shock EA into EAFE, out across EF
                fan = self.fan_piece("small", st.xi_C, K, st.phi_R, pe, False, n)
                Kt = self.tail_K("small", pe, float(fan.xi[-1]))
                return [fan, self.tail_piece("small", Kt, pe, st.phi_E, False, n)]
            lo = st.phi_E
        else:
            lo = st.phi_R
        pd = self.fan_exit("small", st.xi_C, K, lo, 0.0, st.xi_DA, start=False) if lo > 0 else 0.0
        pd = 0.0 if pd is None else pd
        if self.tail and pd >= lo:  # (exactly through E)
            pd = lo
        return [self.fan_piece("small", st.xi_C, K, st.phi_R, pd, False, n)]

    def large(self, psi_e: float, n: int) -> list[_Piece]:
        st = self.st
        pR = st.psi_R
        K = pR - psi_e  # (3.9)–(3.10): (ξ_in − ξ_C) F′(0)
        pieces: list[_Piece] = []
        pe = None
        if self.tail:
            pe = self.first_root(
                lambda p: K - self.G("large", p) * (st.xi_EA(p) - st.xi_C), st.phi_E, st.phi_R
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
        c_fa = self.first_root(lambda c: self.tail_xi("large", Kt, c) - st.xi_FA(c), pe, st.phi_E)
        c_fa = st.phi_E if c_fa is None else c_fa
        pieces.append(self.tail_piece("large", Kt, pe, c_fa, False, n))
        c_ag = self.first_root(  # (3.30), retraced in the upper domain up to AG
            lambda c: self.tail_xi("large", Kt, c) - st.xi_AG_left(st.phio(c)), c_fa, st.phi_R
        )
        c_ag = st.phi_R if c_ag is None else c_ag
        pieces.append(self.tail_piece("large", Kt, c_fa, c_ag, True, n))
        xi_ag = float(pieces[-1].xi[-1])
        r = float(st.ag_right_of_left(st.phio(c_ag)))
        Ka = (xi_ag - st.xi_A) * float(self.G("large", r))  # (3.31)
        return pieces + self._large_upper_fan(Ka, r, n)

    def _large_upper_fan(self, Ka: float, p0: float, n: int) -> list[_Piece]:
        """Through the A-fan until the shock BC (or GB) (3.12)–(3.13)."""
        st = self.st
        # the path runs towards φ_M (= 1° where F + (1−φ)F′ = 0; 1 for a convex flux)
        pm = 1.0 if st.convex else float(self.f.phi_crit)
        if not self.tail:
            pb = self.fan_exit("large", st.xi_A, Ka, p0, pm, st.xi_BC)
            pb = pm if pb is None else pb
            return [self.fan_piece("large", st.xi_A, Ka, p0, pb, True, n)]
        # the rays end on BC (φ ≤ φ_B), GB (φ_B..φ_G) or AG (φ ≥ φ_G): scan each range with its
        # own shock, in the order the path meets them
        bounds = sorted(
            {p0, pm, *(b for b in (st.phi_B, st.phi_G) if min(p0, pm) < b < max(p0, pm))},
            reverse=p0 > pm,
        )
        pb = pm
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            mid = 0.5 * (a + b)
            shock = (
                st.xi_BC if mid <= st.phi_B else (st.xi_GB if mid <= st.phi_G else st.xi_AG_right)
            )
            r = self.fan_exit("large", st.xi_A, Ka, a, b, shock, start=(a == p0))
            if r is not None:
                pb = r
                break
        return [self.fan_piece("large", st.xi_A, Ka, p0, pb, True, n)]


def _machinery(sol: BreakingWaveSolution) -> _Paths:
    m = getattr(sol, "_paths", None)
    if m is None:
        m = _Paths(sol)
        sol._paths = m  # type: ignore[attr-defined]
    return m


# -------------------------------------------------------------------------------------
# public API
# -------------------------------------------------------------------------------------


def entry_range(sol: BreakingWaveSolution, species: str) -> tuple[float, float]:
    """Open interval of physical entry heights: (z_R, H_up) small, (H_down, z_R) large."""
    fr = sol.frame
    return (fr.z_R, fr.Hup) if species == "small" else (fr.Hdown, fr.z_R)


def default_x_start(sol: BreakingWaveSolution, species: str) -> float:
    """A start line just outside the wave: upstream for small, downstream for large."""
    x0, x1 = sol.frame.x_of_xi(sol.domain[0]), sol.frame.x_of_xi(sol.domain[1])
    if not np.isfinite(x0):
        x0 = sol.frame.x_of_xi(sol.struct.xi_A) - 2.0 * (x1 - sol.frame.x_of_xi(sol.struct.xi_A))
    m = 0.1 * (x1 - x0)
    return float(x0 - m) if species == "small" else float(x1 + m)


def _check(sol: BreakingWaveSolution, species: str, z: float, x_start: float | None) -> float:
    if species not in SPECIES:
        raise ValueError(f"species must be 'large' or 'small', got {species!r}")
    lo, hi = entry_range(sol, species)
    try:
        zf = float(z)
    except (TypeError, ValueError):
        raise ValueError(
            f"z_enter must be a number in ({lo:.6g}, {hi:.6g}) for {species} particles"
        ) from None
    if not (lo < zf < hi):
        raise ValueError(
            f"z_enter must lie in ({lo:.6g}, {hi:.6g}) for {species} particles "
            f"({'above' if species == 'small' else 'below'} z_R = {sol.frame.z_R:.6g}), got {z!r}"
        )
    xs = default_x_start(sol, species) if x_start is None else float(x_start)
    fr = sol.frame
    if species == "small":
        edge = fr.x_of_xi(sol.domain[0])
        if not xs <= edge:
            raise ValueError(
                f"x_start must be <= {edge:.6g} (upstream of the wave) for small particles, got {x_start!r}"
            )
    else:
        edge = fr.x_of_xi(sol.domain[1])
        if not xs >= edge:
            raise ValueError(
                f"x_start must be >= {edge:.6g} (downstream of the wave) for large particles, got {x_start!r}"
            )
    return xs


def _time(fr, xi: FloatArray, z: FloatArray, w: FloatArray) -> float:
    """t̂ = ∫ (û dξ + ŵ dẑ)/(û² + ŵ²) along a sampled path (midpoint rule)."""
    zh = (z - fr.Hdown) / fr.dH
    dxi, dzh = np.diff(xi), np.diff(zh)
    zm = 0.5 * (z[1:] + z[:-1])
    u = fr.uhat(zm)
    wm = 0.5 * (w[1:] + w[:-1])
    den = u * u + wm * wm
    ok = den > 0
    return float(np.sum(np.where(ok, (u * dxi + wm * dzh) / np.where(ok, den, 1.0), 0.0)))


def particle_path(
    sol: BreakingWaveSolution,
    species: str,
    z_enter: float,
    x_start: float | None = None,
    n: int = 200,
) -> ParticlePath:
    """The path of one particle entering at height ``z_enter`` (part 4 §3).

    Parameters
    ----------
    sol : BreakingWaveSolution
        The wave.
    species : {"large", "small"}
        Large particles start downstream in the lower domain, small upstream in the upper.
    z_enter : float
        Physical start height, in (z_R, H_up) for small or (H_down, z_R) for large.
    x_start : float, optional
        The start (and finish) line; default just outside the wave.
    n : int
        Samples per piece inside the wave.
    """
    xs = _check(sol, species, z_enter, x_start)
    m = _machinery(sol)
    fr = sol.frame
    upper_in = species == "small"
    psi_e = float(fr.psi_of_z(z_enter))
    pieces = m.small(psi_e, n) if species == "small" else m.large(psi_e, n)
    xi_s = float(fr.xi_of_x(xs))
    # outside: horizontal in the species' own pure phase
    first, last = pieces[0], pieces[-1]
    pure = 1.0 if species == "small" else 0.0
    pieces.insert(
        0,
        _Piece(
            "outside",
            np.array([xi_s, first.xi[0]]),
            np.array([psi_e, psi_e]),
            upper_in,
            np.array([pure, pure]),
        ),
    )
    psi_x = float(last.psi[-1])
    pieces.append(
        _Piece(
            "outside",
            np.array([last.xi[-1], xi_s]),
            np.array([psi_x, psi_x]),
            not upper_in,
            np.array([pure, pure]),
        )
    )
    t_hat = 0.0
    xi_all, psi_all, up_all, z_all = [], [], [], []
    # one inversion z(ψ) for the whole path (each point on its branch)
    sizes = np.cumsum([pc.psi.size for pc in pieces])[:-1]
    z_cat = fr.z_of_psi(
        np.concatenate([pc.psi for pc in pieces]),
        np.concatenate([np.full(pc.psi.shape, pc.upper) for pc in pieces]),
    )
    z_parts = np.split(z_cat, sizes)
    z_parts[0][:] = float(z_enter)  # the start height itself (exact, not re-inverted)
    for pc, z in zip(pieces, z_parts, strict=True):
        if pc.region == "outside":
            u = float(fr.uhat(z[0]))
            t_hat += abs((pc.xi[-1] - pc.xi[0]) / u) if u != 0 else np.inf
        else:
            t_hat += _time(fr, pc.xi, z, m.v(species, pc.phi))
        xi_all.append(pc.xi)
        psi_all.append(pc.psi)
        up_all.append(np.full(pc.xi.shape, pc.upper))
        z_all.append(z)
    regions: list[str] = []
    for pc in pieces[1:-1]:
        if not regions or regions[-1] != pc.region:
            regions.append(pc.region)
    xi = np.concatenate(xi_all)
    z = np.concatenate(z_all)
    return ParticlePath(
        species=species,
        z_enter=float(z_enter),
        z_exit=float(z_all[-1][-1]),
        psi_enter=psi_e,
        psi_exit=psi_x,
        recirculation_time=float(fr.t_of_that(t_hat)),
        regions=regions,
        x=fr.x_of_xi(xi),
        z=z,
        xi=xi,
        psi=np.concatenate(psi_all),
        upper=np.concatenate(up_all),
        x_start=xs,
    )


def particle_paths(
    sol: BreakingWaveSolution, species: str, z_enter, x_start: float | None = None, n: int = 200
) -> list[ParticlePath]:
    """:func:`particle_path` for each entry height."""
    return [particle_path(sol, species, float(z), x_start, n) for z in np.atleast_1d(z_enter)]


def recirculation_times(
    sol: BreakingWaveSolution, species: str, z_enter, x_start: float | None = None, n: int = 120
) -> tuple[FloatArray, FloatArray]:
    """Recirculation times and exit heights over entry heights (fig. 16)."""
    paths = particle_paths(sol, species, z_enter, x_start, n)
    return (np.array([p.recirculation_time for p in paths]), np.array([p.z_exit for p in paths]))


def critical_heights(sol: BreakingWaveSolution) -> dict[str, float | None]:
    """Ψ*_E^s, Ψ*_A^s (small) and Ψ*_A^l (large) with their physical heights (figs 14–15).

    For the lens structures only Ψ*_A^l = 0 is defined (every large particle crosses AC).
    """
    st, fr = sol.struct, sol.frame
    m = _machinery(sol)
    out: dict[str, float | None] = {
        "Psi_E_small": None,
        "Psi_A_small": None,
        "Z_E_small": None,
        "Z_A_small": None,
    }
    psi_al = st.psi_R + (st.xi_C - st.xi_A) * st.F_R  # (3.24)
    out["Psi_A_large"] = float(psi_al)
    out["Z_A_large"] = float(fr.z_of_psi(psi_al, False))
    if not m.tail:
        return out
    # small path through E: back through the C-fan and the A-fan to GB
    Kc = (st.xi_E - st.xi_C) * float(m.G("small", st.phi_E))
    xi_ac = st.xi_C + Kc / st.F_R
    Ka = (xi_ac - st.xi_A) * st.F_R
    pg = m.first_root(lambda p: st.xi_A + Ka / m.G("small", p) - st.xi_GB(p), st.phi_B, st.phi_G)
    if pg is not None:
        out["Psi_E_small"] = float(m._psi_GB(np.asarray(pg)))
        out["Z_E_small"] = float(fr.z_of_psi(out["Psi_E_small"], True))
    # small path through A: the tail path with ξ(φ_R) = ξ_A, traced back to FG
    K = float(m.Gt("small", st.phi_R) * (st.xi_A - st.xi_C) - m.H("small", st.phi_R))
    xi_fg = float(m.tail_xi("small", K, st.phi_E))
    psi_as = st.psi_R - float(sol.flux.dF(1.0)) * (xi_fg - st.xi_F)
    out["Psi_A_small"] = psi_as
    out["Z_A_small"] = float(fr.z_of_psi(psi_as, True))
    return out
