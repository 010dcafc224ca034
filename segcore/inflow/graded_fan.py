"""The semi-shock DE and the non-centred expansion fan DEFD of normally graded inflow.

Gajjar & Gray (2014), J. Fluid Mech. 757 (part 2 of the reference), §6.2, (6.15)–(6.25).

The fan is parametrised by the concentration ``s`` of the centred-fan characteristic (6.2)
that meets the semi-shock DE.  The characteristic leaving DE there, tangent to it, carries
the *upper image* p = s° ∈ (φ_inf, 1] of (3.6) (the point whose tangent passes through s).
At D, s = φ_D and p = 1 (3.9).

- cubic flux: closed forms, (3.7) for p, (6.18) for DE, and a quartic in |3γs − (1+γ)|^{2/3}
  for the inverse map (ξ, ψ) → s, solved by monotone Newton iteration;
- any other flux: p by bracketed root finding, (6.15) by ``solve_ivp``, tabulated on a fine
  grid and interpolated by cubic Hermite splines with exact derivatives.

The shocks bounding the fan from above ((6.20)–(6.24), and the shock from the point where DE
meets the semi-shock AC, see :mod:`segcore.inflow.graded`) are integrated by
:func:`fan_shock` with ``solve_ivp`` for any flux, as the linear ODE
ξ'(s)(chord(c, p) − F′(p)) = F″(p) p′(s) (ξ − ξ_DE(s)), which is (6.22) for c = 0.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy import optimize
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicHermiteSpline

from .._typing import FloatArray
from ..flux import CubicFlux, Flux, defined, vbisect

__all__ = ["NonCentredFan", "FanShock", "ClosedFormEF", "fan_shock", "upper_image"]

_RTOL = 1e-12
_ATOL = 1e-14
#: evaluation budget of one shock integration (typical use: 1e3–3e3)
_MAX_RHS = 50_000


def upper_image(flux: Flux, s: ArrayLike) -> FloatArray:
    """The upper image p ∈ [φ_inf, 1] of s ∈ [φ_D, φ_inf]: F′(p) = (F(s) − F(p))/(s − p) (3.6).

    For the cubic this is (3.7), p = ((1+γ)/γ − s)/2.  Otherwise the tangent intercept
    T(t) = F(t) + F′(t)(s − t) − F(s) is strictly decreasing on (φ_inf, 1] and changes sign
    there for s ∈ [φ_D, φ_inf], so the root is bracketed.
    """
    s = np.asarray(s, dtype=float)
    if isinstance(flux, CubicFlux):
        g = flux.gamma
        return 0.5 * ((1.0 + g) / g - s)  # (3.7), part 2
    pinf = defined(flux.phi_inf, "phi_inf")

    def T(t: FloatArray) -> FloatArray:
        return flux.F(t) + flux.dF(t) * (s - t) - flux.F(s)

    if s.size == 1:  # scalar path (ODE right-hand sides): Brent's method
        sv = float(s.reshape(-1)[0])

        def t1(t: float) -> float:
            return float(flux.F(t) + flux.dF(t) * (sv - t) - flux.F(sv))

        lo_v, hi_v = t1(pinf), t1(1.0)
        if hi_v >= 0.0:
            return np.ones_like(s)
        if lo_v <= 0.0:
            return np.full_like(s, pinf)
        return np.full_like(s, optimize.brentq(t1, pinf, 1.0, xtol=1e-15, rtol=1e-15))
    return vbisect(T, np.full_like(s, pinf), np.ones_like(s))


class NonCentredFan:
    """Semi-shock DE (6.15)/(6.18) and the non-centred fan characteristics (6.19).

    Parameters
    ----------
    flux : Flux
        A non-convex flux.
    psiA, Sr : float
        Inflow interface height and segregation number.
    s_max : float
        The largest centred-fan concentration needed (φ_C); the tables cover [φ_D, s_max].
    """

    def __init__(
        self, flux: Flux, psiA: float, Sr: float, s_max: float, n_table: int = 801
    ) -> None:
        self.flux, self.psiA, self.Sr = flux, float(psiA), float(Sr)
        self.cubic = isinstance(flux, CubicFlux)
        # γ and A of the cubic (3.4) for the closed forms; NaN for any other flux
        self.g, self.A = (flux.gamma, flux.A) if isinstance(flux, CubicFlux) else (np.nan, np.nan)
        self.s_D = defined(flux.phi_D, "phi_D")
        self.s_max = float(s_max)
        fD = float(flux.F(self.s_D) + (1.0 - self.s_D) * flux.dF(self.s_D))
        self.xi_D = self.psiA / (self.Sr * fD)  # (6.14)
        if self.cubic:
            g, A = self.g, self.A
            # (6.18): ξ_DE = K |3γs − (1+γ)|^{-8/3}, K = ψ_Aγ²/(S_r A) (256/(2γ−1))^{1/3}
            self.K = self.psiA * g * g / (self.Sr * A) * (256.0 / (2.0 * g - 1.0)) ** (1.0 / 3.0)
            return
        s = np.linspace(self.s_D, self.s_max, n_table)
        p = upper_image(flux, s)
        rate = self._log_rate(s, p)  # d ln ξ/ds, (6.15)
        sol = solve_ivp(
            lambda t, y: self._log_rate(np.array([t]), upper_image(flux, np.array([t]))),
            (self.s_D, self.s_max),
            [math.log(self.xi_D)] if self.xi_D > 0 else [0.0],
            method="DOP853",
            rtol=_RTOL,
            atol=_ATOL,
            dense_output=True,
        )
        lnxi = sol.sol(s)[0]
        self._lnxi = CubicHermiteSpline(s, lnxi, rate)
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            dp = self._dp_exact(s, p)
        # F″(p) = 0 at p = 1 (quartic at γ = 1) makes the exact slope 0/0 at D: use the
        # tabulated slope there instead of an unbounded Hermite derivative
        bad = ~np.isfinite(dp) | (np.abs(dp) > 1e6)
        if bad.any():
            dp = np.where(bad, np.gradient(p, s), dp)
        self._p = CubicHermiteSpline(s, p, dp)
        self._xi0 = self.xi_D > 0

    # -- the map s → p and the semi-shock DE --------------------------------------------
    def _log_rate(self, s: FloatArray, p: FloatArray) -> FloatArray:
        f = self.flux
        return f.d2F(s) / (f.dF(p) - f.dF(s))  # (6.15), part 2

    def _dp_exact(self, s: FloatArray, p: FloatArray) -> FloatArray:
        f = self.flux
        d = f.d2F(p) * (p - s)
        return (f.dF(p) - f.dF(s)) / np.where(np.abs(d) > 1e-300, d, 1e-300)

    def p(self, s: ArrayLike) -> FloatArray:
        """Concentration p = s° carried by the tangent characteristic leaving DE at s."""
        s = np.asarray(s, dtype=float)
        if self.cubic:
            return upper_image(self.flux, s)
        return self._p(s)

    def dp(self, s: ArrayLike) -> FloatArray:
        """dp/ds."""
        s = np.asarray(s, dtype=float)
        if self.cubic:
            return np.full_like(s, -0.5)
        return self._dp_exact(s, self.p(s))

    def xi_DE(self, s: ArrayLike) -> FloatArray:
        """ξ on the semi-shock DE where it meets the centred characteristic s (6.18)."""
        s = np.asarray(s, dtype=float)
        if self.cubic:
            g = self.g
            w = np.abs(3.0 * g * s - (1.0 + g))
            return self.K * w ** (-8.0 / 3.0)  # (6.18a), part 2
        if self.xi_D == 0.0:
            return np.zeros_like(s)
        return self.xi_D * np.exp(self._lnxi(s) - self._lnxi(self.s_D))

    def psi_DE(self, s: ArrayLike) -> FloatArray:
        """ψ on DE, on the centred characteristic s (6.18b)."""
        s = np.asarray(s, dtype=float)
        return self.psiA - self.Sr * self.flux.dF(s) * self.xi_DE(s)

    def s_at_xi(self, xi: ArrayLike) -> FloatArray:
        """The parameter s ∈ [φ_D, s_max] with ξ_DE(s) = ξ (clipped to the range)."""
        xi = np.asarray(xi, dtype=float)
        if self.cubic:
            g = self.g
            safe = np.where(xi > 0, xi, 1.0)
            w = np.where(xi > 0, (self.K / safe) ** (3.0 / 8.0), np.inf)
            s = ((1.0 + g) - w) / (3.0 * g)
            return np.clip(s, self.s_D, self.s_max)
        # ln ξ_DE is tabulated and monotone: interpolate, then two Newton steps
        knots = self._lnxi.x
        lnx = self._lnxi(knots)
        target = np.log(np.clip(xi, float(self.xi_DE(self.s_D)), float(self.xi_DE(self.s_max))))
        sv = np.interp(target, lnx, knots)
        for _ in range(2):
            rate = self._lnxi(sv, 1)
            sv = np.clip(sv - (self._lnxi(sv) - target) / rate, self.s_D, self.s_max)
        return sv

    # -- the inverse map of the fan (6.19) -----------------------------------------------
    def line_psi(self, s: ArrayLike, xi: ArrayLike) -> FloatArray:
        """ψ at ξ on the fan characteristic leaving DE at s (6.19)."""
        s = np.asarray(s, dtype=float)
        x0 = self.xi_DE(s)
        return self.psi_DE(s) - self.Sr * self.flux.dF(self.p(s)) * (np.asarray(xi) - x0)

    def invert(self, xi: FloatArray, psi: FloatArray, s_hi: float) -> FloatArray:
        """The parameter s of the fan characteristic through (ξ, ψ), tangency left of ξ.

        Returns NaN where no such s ∈ [φ_D, s_hi] exists (the point is not in the fan).
        """
        xi = np.asarray(xi, dtype=float)
        psi = np.asarray(psi, dtype=float)
        if self.cubic:
            return self._invert_cubic(xi, psi, s_hi)
        # on tangents whose tangency lies left of ξ, ψ at ξ is monotone in s
        top = np.minimum(self.s_at_xi(xi), s_hi)
        lo = np.full_like(xi, self.s_D)
        r_lo = self.line_psi(lo, xi) - psi
        r_hi = self.line_psi(top, xi) - psi
        ok = (np.sign(r_lo) * np.sign(r_hi) <= 0) & (xi >= self.xi_D)
        s = vbisect(lambda t: self.line_psi(t, xi) - psi, lo, np.where(ok, top, lo), xtol=1e-9)
        # Newton polish: d/ds of (6.19) at fixed ξ is −S_r F″(p) p′ (ξ − ξ_DE) (DE's slope
        # is −S_r F′(p)); skipped where it vanishes (at the tangency)
        for _ in range(2):
            d = -self.Sr * self.flux.d2F(self.p(s)) * self.dp(s) * (xi - self.xi_DE(s))
            good = np.abs(d) > 1e-8
            step = (self.line_psi(s, xi) - psi) / np.where(good, d, 1.0)
            s = np.where(good, np.clip(s - step, lo, np.where(ok, top, lo)), s)
        return np.where(ok, s, np.nan)

    def _invert_cubic(self, xi: FloatArray, psi: FloatArray, s_hi: float) -> FloatArray:
        g, A, Sr = self.g, self.A, self.Sr
        q = 1.0 - g + g * g
        K3 = 3.0 * self.K
        # with u = |w|^{2/3}, w = 3γs − (1+γ): ξu⁴ − 4Bu + 3K = 0,
        # B = 3γ(ψ_A − ψ)/(S_r A) + qξ; the valid root is the larger one (tangency left of ξ)
        B = 3.0 * g * (self.psiA - psi) / (Sr * A) + q * xi
        out = np.full(xi.shape, np.nan)
        good = (xi > 0) & (B > 0)
        xs, Bs = xi[good], B[good]
        umin = np.cbrt(Bs / xs)  # minimum of the convex h(u) = ξu⁴ − 4Bu + 3K
        u2 = umin * umin
        has = xs * (u2 * u2) - 4.0 * Bs * umin + K3 <= 0
        idx = np.flatnonzero(good)[has]
        xs, Bs, umin = xs[has], Bs[has], umin[has]
        # Ferrari: u⁴ + a u + b = 0, a = −4B/ξ, b = 3K/ξ; resolvent m³ − b m − a²/8 = 0
        rx = 1.0 / xs
        a = -4.0 * Bs * rx
        b = K3 * rx
        P, Q = -b, -0.125 * a * a
        disc = 0.25 * Q * Q + P * P * P / 27.0
        m = np.empty_like(disc)
        one = disc >= 0  # one real root: Cardano; three: the largest, trigonometric form
        if one.all():
            sq = np.sqrt(disc)
            m = np.cbrt(-0.5 * Q + sq) + np.cbrt(-0.5 * Q - sq)
        else:
            sq = np.sqrt(disc[one])
            m[one] = np.cbrt(-0.5 * Q[one] + sq) + np.cbrt(-0.5 * Q[one] - sq)
            Pt, Qt = P[~one], Q[~one]
            cosarg = np.clip((1.5 * Qt / Pt) * np.sqrt(-3.0 / Pt), -1.0, 1.0)
            m[~one] = 2.0 * np.sqrt(-Pt / 3.0) * np.cos(np.arccos(cosarg) / 3.0)
        r2m = np.sqrt(2.0 * m)
        u = 0.5 * (r2m + np.sqrt(np.maximum(-2.0 * m - 2.0 * a / r2m, 0.0)))
        u = np.maximum(u, umin)
        B4 = 4.0 * Bs
        for _ in range(2):  # polish (monotone from the right of the larger root)
            u2 = u * u
            h = xs * (u2 * u2) - B4 * u + K3
            dh = 4.0 * xs * (u2 * u) - B4
            pos = dh > 0
            u = np.where(pos, u - h / np.where(pos, dh, 1.0), u)
        s = ((1.0 + g) - u * np.sqrt(u)) / (3.0 * g)
        inside = (s >= self.s_D - 1e-13) & (s <= s_hi + 1e-13)
        out[idx] = np.where(inside, np.clip(s, self.s_D, s_hi), np.nan)
        return out


class FanShock:
    """A shock bounding the non-centred fan from above, tabulated in the fan parameter s.

    ``xi(s)``/``psi(s)`` are its coordinates where the fan characteristic s meets it.
    """

    def __init__(self, s: FloatArray, xi: FloatArray, dxi: FloatArray, fan: NonCentredFan) -> None:
        order = np.argsort(s)
        self.s = s[order]
        self._xi = CubicHermiteSpline(self.s, xi[order], dxi[order])
        self.fan = fan
        self.s_lo, self.s_hi = float(self.s[0]), float(self.s[-1])

    def xi(self, s: ArrayLike) -> FloatArray:
        return self._xi(np.clip(np.asarray(s, dtype=float), self.s_lo, self.s_hi))

    def psi(self, s: ArrayLike) -> FloatArray:
        return self.fan.line_psi(s, self.xi(s))


class ClosedFormEF:
    """Shock EF of the cubic in closed form (6.24)–(6.25), parametrised by s ∈ [φ_D, φ_E].

    (6.25b) is read with |3γu − (1+γ)|^{-2/3}; checked against :func:`fan_shock` to 1e-12.
    """

    def __init__(self, fan: NonCentredFan, s_E: float, xi_E: float) -> None:
        self.fan = fan
        self.s_lo, self.s_hi = fan.s_D, float(s_E)
        self.c0 = float(self._g1(np.array(s_E))) * xi_E - float(self._g2(np.array(s_E)))

    def _g1(self, u: FloatArray) -> FloatArray:
        g, A = self.fan.g, self.fan.A
        return A / (4.0 * g) * u * (1.0 + g - g * u) ** 2  # (6.25a), part 2

    def _g2(self, u: FloatArray) -> FloatArray:
        g, pa, Sr = self.fan.g, self.fan.psiA, self.fan.Sr
        w = np.abs(3.0 * g * u - (1.0 + g))
        return (
            pa * g / Sr * (4.0 / (2.0 * g - 1.0)) ** (1.0 / 3.0) * u * w ** (-2.0 / 3.0)
        )  # (6.25b)

    def xi(self, s: ArrayLike) -> FloatArray:
        s = np.clip(np.asarray(s, dtype=float), self.s_lo, self.s_hi)
        g1 = self._g1(s)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(
                g1 > 0, (self.c0 + self._g2(s)) / np.where(g1 > 0, g1, 1.0), np.inf
            )  # (6.24a)

    def psi(self, s: ArrayLike) -> FloatArray:
        return self.fan.line_psi(s, self.xi(s))  # (6.24b)


def _shock_den(fan: NonCentredFan, c: float, s: FloatArray, p: FloatArray) -> FloatArray:
    """chord(c, p) − F′(p), the denominator of the shock ODE, along the fan parameter s.

    For the cubic and c ∈ {0, 1} it is factorised in s, so that no digits are lost where
    p → 1 (s → φ_D): with p = ((1+γ)/γ − s)/2 (3.7),
    chord(1, p) − F′(p) = −A(1 − p)(1 − 2γp) = A(γs − (1 − γ))(1 − s)/2 and
    chord(0, p) − F′(p) = A p (1 + γ − 2γp) = Aγ s p.
    Forming 1 − p from p instead leaves a relative error ~1e-16/(1 − p) in the right-hand
    side, which stalls the step-size control of the integrator as ψ_A → 0 near γ = 1.
    """
    f = fan.flux
    if fan.cubic and c in (0.0, 1.0):
        g, A = fan.g, fan.A
        if c == 1.0:
            return A * (g * s - (1.0 - g)) * (1.0 - s) / 2.0
        return A * g * s * p
    return f.chord(np.full_like(s, c), p) - f.dF(p)


def fan_shock(
    fan: NonCentredFan,
    c: float,
    s0: float,
    xi0: float,
    s_end: float,
    psi_stop: float | None = None,
    n: int = 801,
    xi_cap: float | None = None,
) -> tuple[FanShock, float]:
    """Integrate the shock between the constant state ``c`` above and the fan below.

    From (ξ0 at fan parameter s0) towards s_end (< s0), optionally stopping where ψ reaches
    ``psi_stop``, or where ξ exceeds ``xi_cap`` (used when F′(1) = 0 puts F at infinity).
    The jump condition (4.9) along the characteristic s of (6.19) gives
    dξ/ds = F″(p) p′ (ξ − ξ_DE)/(chord(c, p) − F′(p)), which is (6.22) for c = 0.

    Returns the tabulated shock and the parameter at which it stopped.
    """
    f = fan.flux

    calls = [0]

    def rhs(s: float, y: FloatArray) -> FloatArray:
        # the work is bounded by construction: a smooth right-hand side needs a few thousand
        # evaluations over the whole span (the step control is scale-free in ln s)
        calls[0] += 1
        if calls[0] > _MAX_RHS:
            raise RuntimeError(
                f"fan_shock: no convergence within {_MAX_RHS} right-hand-side evaluations "
                f"(c={c}, s in [{s_end}, {s0}], psi_A={fan.psiA})"
            )
        sa = np.array([s])
        # trial points of the step control may leave the range (F′(1) = 0: ξ → ∞); the
        # result is sanitised below, so floating-point exceptions are not errors here
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            p = fan.p(sa)
            den = _shock_den(fan, c, sa, p)
            num = f.d2F(p) * fan.dp(sa) * (y[0] - fan.xi_DE(sa))
            r = num / np.where(den != 0, den, 1e-300)
        return np.nan_to_num(r, nan=0.0, posinf=1e300, neginf=-1e300)

    events = []
    if psi_stop is not None:

        def hit(s: float, y: FloatArray) -> float:
            with np.errstate(over="ignore", invalid="ignore"):
                v = float(fan.line_psi(np.array([s]), y[0])[0] - psi_stop)
            return v if math.isfinite(v) else math.copysign(1e300, v) if v == v else 1e300

        hit.terminal = True  # type: ignore[attr-defined]  # solve_ivp reads event attributes
        events.append(hit)
    if xi_cap is not None:

        def cap(s: float, y: FloatArray) -> float:
            return float(y[0] - xi_cap)

        cap.terminal = True  # type: ignore[attr-defined]  # solve_ivp reads event attributes
        events.append(cap)
    sol = solve_ivp(
        rhs,
        (s0, s_end),
        [xi0],
        method="DOP853",
        rtol=_RTOL,
        atol=_ATOL,
        dense_output=True,
        events=events or None,
    )
    s_stop = float(sol.t[-1])
    if sol.status == 1:
        s_stop = min((float(te[0]) for te in sol.t_events if len(te)), key=lambda t: abs(t - s0))
    # tabulate on the solver's own (adaptive) steps, subdivided, plus a uniform grid
    ts = sol.t[np.abs(sol.t - s0) <= abs(s_stop - s0)]
    ts = np.append(ts, s_stop)
    sub = ts[:-1, None] + np.diff(ts)[:, None] * np.linspace(0.0, 1.0, 6)[None, :-1]
    grid = np.unique(np.concatenate([sub.ravel(), [s_stop], np.linspace(s0, s_stop, n)]))
    xi = sol.sol(grid)[0]
    p = fan.p(grid)
    den = _shock_den(fan, c, grid, p)
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        dxi = f.d2F(p) * fan.dp(grid) * (xi - fan.xi_DE(grid)) / np.where(den != 0, den, 1e-300)
    # where p → 1 with F′(1) = 0 the slope is unbounded (den → 0): use the tabulated slope
    bad = ~np.isfinite(dxi) | (np.abs(dxi) > 1e200)
    if bad.any():
        dxi = np.where(bad, np.gradient(xi, grid), dxi)
    return FanShock(grid, xi, dxi, fan), s_stop
