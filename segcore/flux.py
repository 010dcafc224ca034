"""Segregation flux functions F(φ) and their registry.

Gajjar & Gray (2014), *Asymmetric flux models for particle-size segregation in granular
avalanches*, J. Fluid Mech. 757 (part 2 of the reference), §2–3; Gajjar et al. (2016),
J. Fluid Mech. 794 (part 4), §1.3; van der Vaart et al. (2015), PRL 114 (part 3), (3.5).

The class of admissible fluxes (part 2 §3): F(0) = F(1) = 0, F > 0 on (0, 1), a single
maximum F(φ_max) = 1/4 with 0 < φ_max ≤ 1/2, and at most one inflexion point in (φ_max, 1).

The quadratic (2.14) and the cubic (3.4) use closed forms.  Any other member works through
the numerical fallbacks of :class:`Flux` (vectorised bracketed root finding), so everything
downstream accepts a user-supplied ``F`` via :class:`CustomFlux`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import optimize

from ._typing import FloatArray
from .params import check_number

__all__ = [
    "Flux",
    "QuadraticFlux",
    "CubicFlux",
    "QuarticFlux",
    "TunuguntlaFlux",
    "CustomFlux",
    "FLUXES",
    "register_flux",
    "make_flux",
    "cubic_A",
    "check_unit",
    "family_params",
    "takes_gamma",
    "resolve_flux",
    "vbisect",
    "defined",
]

_EPS = 1e-13


def defined(value: float | None, name: str) -> float:
    """``value`` as a float where the caller's case guarantees it (e.g. φ_D of a non-convex flux).

    The special points :attr:`Flux.phi_inf`, :attr:`Flux.phi_crit` and :attr:`Flux.phi_D` are
    ``None`` for a convex flux; a structure that exists only for non-convex fluxes reads them
    through this, and a ``ValueError`` names the point if the guarantee is broken.
    """
    if value is None:
        raise ValueError(f"{name} is undefined here (None: the flux is convex)")
    return float(value)


def check_unit(name: str, value: float, lo: float = 0.0, hi: float = 1.0) -> float:
    """``value`` as a finite float in [lo, hi] (booleans refused), else ``ValueError``.

    A thin alias of :func:`segcore.params.check_number` kept for its many callers.
    """
    return check_number(name, value, lo, hi)


def vbisect(
    f: Callable[[FloatArray], FloatArray],
    lo: ArrayLike,
    hi: ArrayLike,
    *,
    xtol: float = 1e-15,
    maxiter: int = 200,
) -> FloatArray:
    """Vectorised bracketed root solve: bisection, then one secant step on the last bracket.

    ``f`` maps an array to an array of the same shape.  ``f(lo)`` and ``f(hi)`` must have
    opposite signs (or be zero) element-wise.  Every element is bisected until its bracket
    is narrower than ``xtol·(1 + |a|)`` (or ``maxiter`` halvings); the secant point of the
    final bracket is returned when it lies inside it, else the midpoint.  Only the signs of
    ``f`` are used until that last step, so infinite values at the brackets are harmless.
    Accurate to about ``xtol`` in the argument.
    """
    a = np.array(lo, dtype=float, copy=True)
    b = np.array(hi, dtype=float, copy=True)
    a, b = np.broadcast_arrays(a, b)
    a = a.copy()
    b = b.copy()
    fa = np.asarray(f(a), dtype=float)
    fb = np.asarray(f(b), dtype=float)
    for _ in range(maxiter):
        width = np.abs(b - a)
        if np.all(width <= xtol * (1.0 + np.abs(a))):
            break
        m = 0.5 * (a + b)
        fm = np.asarray(f(m), dtype=float)
        left = np.sign(fm) == np.sign(fa)
        a = np.where(left, m, a)
        fa = np.where(left, fm, fa)
        b = np.where(left, b, m)
        fb = np.where(left, fb, fm)
    denom = fb - fa
    with np.errstate(invalid="ignore", divide="ignore"):
        sec = a - fa * (b - a) / np.where(denom == 0, 1.0, denom)
    ok = (denom != 0) & (sec >= np.minimum(a, b)) & (sec <= np.maximum(a, b))
    return np.where(ok, sec, 0.5 * (a + b))


class Flux:
    """Base class of a segregation flux F(φ) on [0, 1].

    Subclasses provide :meth:`F`; the closed-form members override the derivatives and the
    special points.  The numerical fallbacks are accurate to ~1e-12.

    Attributes
    ----------
    name : str
        Registry name of the family.
    params : dict
        The parameters the flux was built from.
    """

    name: str = "flux"

    def __init__(self) -> None:
        self.params: dict[str, float] = {}
        self._cache: dict[str, Any] = {}

    # -- the function and its derivatives ---------------------------------------------
    def F(self, phi: ArrayLike) -> FloatArray:
        """The flux F(φ)."""
        raise NotImplementedError  # pragma: no cover - abstract

    def dF(self, phi: ArrayLike) -> FloatArray:
        """F′(φ); numerical (fourth-order central differences) unless overridden."""
        p = np.asarray(phi, dtype=float)
        h = 1e-4
        return (-self.F(p + 2 * h) + 8 * self.F(p + h) - 8 * self.F(p - h) + self.F(p - 2 * h)) / (
            12 * h
        )

    def d2F(self, phi: ArrayLike) -> FloatArray:
        """F″(φ); numerical unless overridden."""
        p = np.asarray(phi, dtype=float)
        h = 1e-4
        return (self.dF(p + h) - self.dF(p - h)) / (2 * h)

    def __call__(self, phi: ArrayLike) -> FloatArray:
        return self.F(phi)

    # -- segregation velocities (3.1) --------------------------------------------------
    def w_large(self, phi: ArrayLike, Sr: float = 1.0) -> FloatArray:
        """Large-particle segregation velocity relative to the bulk, S_r F/(1−φ) (3.1a)."""
        p = np.asarray(phi, dtype=float)
        one_m = 1.0 - p
        safe = np.where(one_m > 1e-6, one_m, 1.0)
        val = self.F(p) / safe
        # limit φ → 1: F/(1−φ) → −F′(1)
        return Sr * np.where(one_m > 1e-6, val, -self.dF(np.ones_like(p)))

    def w_small(self, phi: ArrayLike, Sr: float = 1.0) -> FloatArray:
        """Small-particle segregation velocity relative to the bulk, −S_r F/φ (3.1b)."""
        p = np.asarray(phi, dtype=float)
        safe = np.where(p > 1e-6, p, 1.0)
        val = self.F(p) / safe
        return -Sr * np.where(p > 1e-6, val, self.dF(np.zeros_like(p)))

    # -- chords and special points -----------------------------------------------------
    def chord(self, a: ArrayLike, b: ArrayLike) -> FloatArray:
        """Chord slope (F(b) − F(a))/(b − a); the tangent slope F′ where a = b."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        d = b - a
        small = np.abs(d) < 1e-9
        safe = np.where(small, 1.0, d)
        return np.where(small, self.dF(0.5 * (a + b)), (self.F(b) - self.F(a)) / safe)

    @property
    def phi_max(self) -> float:
        """Location of the maximum of F (φ_max = φ_R of part 4)."""
        if "phi_max" not in self._cache:
            self._cache["phi_max"] = float(optimize.brentq(self.dF, 1e-9, 1 - 1e-9, xtol=1e-15))
        return self._cache["phi_max"]

    @property
    def phi_inf(self) -> float | None:
        """The inflexion point in (φ_max, 1], or ``None`` when F is concave (−F convex)."""
        if "phi_inf" not in self._cache:
            grid = np.linspace(self.phi_max, 1.0, 2001)
            d2 = self.d2F(grid)
            idx = np.nonzero(d2 > 1e-10)[0]
            if idx.size == 0:
                self._cache["phi_inf"] = None
            else:
                j = int(idx[0])
                self._cache["phi_inf"] = float(
                    optimize.brentq(self.d2F, grid[j - 1], grid[j], xtol=1e-15)
                )
        return self._cache["phi_inf"]

    @property
    def convex(self) -> bool:
        """True when −S_r F is convex on [0, 1] (no inflexion strictly inside (0, 1))."""
        pi = self.phi_inf
        return pi is None or pi >= 1.0 - 1e-12

    def image(self, phi: ArrayLike) -> FloatArray:
        """Image point φ° of φ (3.6): F′(φ°) = (F(φ) − F(φ°))/(φ − φ°).

        Defined for non-convex fluxes, for φ in [φ_inf, 1]; φ° lies in [φ_max, φ_inf].
        The numerical version brackets the root in (φ_max, φ_inf).
        """
        if self.convex:
            raise ValueError(f"flux {self.name!r} is convex: image points are undefined")
        p = np.asarray(phi, dtype=float)
        pi = defined(self.phi_inf, "phi_inf")

        def g(s: FloatArray) -> FloatArray:
            d = p - s
            safe = np.where(np.abs(d) < 1e-14, 1e-14, d)
            return self.dF(s) * safe - (self.F(p) - self.F(s))

        lo = np.full_like(p, self.phi_max * 0.5)
        return vbisect(g, lo, np.full_like(p, pi))

    @property
    def phi_crit(self) -> float | None:
        """φ_C = φ_crit = 1° (3.8): the maximum large-particle rise velocity (3.3)."""
        if self.convex:
            return None
        if "phi_crit" not in self._cache:
            self._cache["phi_crit"] = float(self.image(np.array(1.0)))
        return self._cache["phi_crit"]

    @property
    def phi_D(self) -> float | None:
        """φ_D, the point whose image is 1 (3.9): F(φ_D) = F′(1)(φ_D − 1); φ_E in part 4."""
        if self.convex:
            return None
        if "phi_D" not in self._cache:
            s = float(self.dF(1.0))

            def g(p: float) -> float:
                return float(self.F(p) - s * (p - 1.0))

            pc = defined(self.phi_crit, "phi_crit")
            # g(0) = F′(1) ≤ 0 and g(φ_C) > 0; F′(1) = 0 gives φ_D = 0 (the cubic at γ = 1)
            g0 = g(0.0)
            self._cache["phi_D"] = (
                0.0 if g0 >= 0 else float(optimize.brentq(g, 0.0, pc, xtol=1e-15))
            )
        return self._cache["phi_D"]

    @property
    def critical_points(self) -> tuple[float, ...]:
        """Interior extrema of F in (0, 1) (roots of F′), for the Godunov flux."""
        if "crit" not in self._cache:
            grid = np.linspace(0.0, 1.0, 4001)
            d = self.dF(grid)
            roots = []
            for j in map(int, np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)):
                roots.append(float(optimize.brentq(self.dF, grid[j], grid[j + 1], xtol=1e-15)))
            self._cache["crit"] = tuple(r for r in roots if 0.0 < r < 1.0)
        return self._cache["crit"]

    @property
    def max_abs_dF(self) -> float:
        """max |F′| over [0, 1] (for CFL conditions)."""
        if "maxdf" not in self._cache:
            grid = np.linspace(0.0, 1.0, 4001)
            self._cache["maxdf"] = float(np.max(np.abs(self.dF(grid))))
        return self._cache["maxdf"]

    def dF_inverse(self, slope: ArrayLike, lo: float = 0.0, hi: float | None = None) -> FloatArray:
        """Invert F′(φ) = slope on the monotone branch [lo, hi] (default [0, φ_inf or 1]).

        Used for the centred rarefaction fans, in which φ is constant on rays of slope
        −S_r F′(φ) (4.7).  Slopes outside the range are clipped to the ends of the branch.
        """
        s = np.asarray(slope, dtype=float)
        if hi is None:
            hi = self.phi_inf if self.phi_inf is not None else 1.0
        ends = self.dF(np.array([lo, hi]))
        smin, smax = min(ends), max(ends)
        sc = np.clip(s, smin, smax)
        return vbisect(lambda p: self.dF(p) - sc, np.full_like(sc, lo), np.full_like(sc, hi))

    def summary(self) -> dict[str, Any]:
        """A JSON-ready dict of the derived quantities (part 2 §3)."""
        return {
            "family": self.name,
            **self.params,
            "A": self.params.get("A"),
            "phi_max": self.phi_max,
            "phi_inf": self.phi_inf,
            "phi_crit": self.phi_crit,
            "phi_D": self.phi_D,
            "convex": self.convex,
        }

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items() if k != "A")
        return f"{type(self).__name__}({args})"

    def key(self) -> tuple[Any, ...]:
        """A hashable key identifying this flux, for caches."""
        return (self.name, tuple(sorted(self.params.items())))


# -------------------------------------------------------------------------------------
# closed-form members
# -------------------------------------------------------------------------------------


def _cubic_phi_max(gamma: float) -> float:
    # root of 3γφ² − 2(1+γ)φ + 1 = 0 below φ_inf, rationalised: no 0/0 as γ → 0
    return 1.0 / ((1.0 + gamma) + math.sqrt(1.0 - gamma + gamma * gamma))


def cubic_A(gamma: float) -> float:
    """Normalisation A_γ of the cubic flux, so that max F = 1/4 (part 3, (3.5)).

    Evaluated as 1/(4 φ_m(1−φ_m)(1−γφ_m)) with the rationalised φ_m, which equals (3.5)
    and is free of the 0/0 of (3.5) as γ → 0 (A_γ → 1, the quadratic flux).
    """
    pm = _cubic_phi_max(gamma)
    return 1.0 / (4.0 * pm * (1.0 - pm) * (1.0 - gamma * pm))


class CubicFlux(Flux):
    """The cubic flux F = A_γ φ(1−φ)(1−γφ) (part 2, (3.4)), γ ∈ [0, 1].

    γ = 0 is the quadratic flux (2.14); −F is non-convex for γ > 1/2.
    """

    name = "cubic"

    def __init__(self, gamma: float = 0.5) -> None:
        super().__init__()
        g = check_unit("gamma", gamma)
        self.gamma = g
        self.A = cubic_A(g)
        self.params = {"gamma": g, "A": self.A}

    def F(self, phi: ArrayLike) -> FloatArray:
        p = np.asarray(phi, dtype=float)
        return self.A * p * (1.0 - p) * (1.0 - self.gamma * p)  # (3.4)

    def dF(self, phi: ArrayLike) -> FloatArray:
        p = np.asarray(phi, dtype=float)
        g = self.gamma
        return self.A * (3.0 * g * p * p - 2.0 * (1.0 + g) * p + 1.0)  # part 4 (2.6)

    def d2F(self, phi: ArrayLike) -> FloatArray:
        p = np.asarray(phi, dtype=float)
        return self.A * (6.0 * self.gamma * p - 2.0 * (1.0 + self.gamma))

    @property
    def phi_max(self) -> float:
        return _cubic_phi_max(self.gamma)

    @property
    def critical_points(self) -> tuple[float, ...]:
        return (self.phi_max,)  # the other root of F′ is ≥ 1 for γ ≤ 1

    @property
    def max_abs_dF(self) -> float:
        # F′ is a parabola with its vertex at φ_inf: the extremes are at 0, 1 and φ_inf
        cands = [0.0, 1.0] + ([self.phi_inf] if self.phi_inf is not None else [])
        return float(np.max(np.abs(self.dF(np.array(cands)))))

    @property
    def phi_inf(self) -> float | None:
        g = self.gamma
        if g < 0.5:
            return None
        return (1.0 + g) / (3.0 * g)  # (3.5)

    @property
    def convex(self) -> bool:
        return self.gamma <= 0.5

    def image(self, phi: ArrayLike) -> FloatArray:
        if self.gamma < 0.5:
            raise ValueError("flux 'cubic' is convex for gamma < 0.5: image points are undefined")
        p = np.asarray(phi, dtype=float)
        return 0.5 * ((1.0 + self.gamma) / self.gamma - p)  # (3.7)

    @property
    def phi_crit(self) -> float | None:
        # defined from γ = 1/2 (where φ_C = φ_D = φ_inf = 1) upwards
        return None if self.gamma < 0.5 else 1.0 / (2.0 * self.gamma)  # (3.8)

    @property
    def phi_D(self) -> float | None:
        return None if self.gamma < 0.5 else (1.0 - self.gamma) / self.gamma  # (3.9)

    def dF_inverse(self, slope: ArrayLike, lo: float = 0.0, hi: float | None = None) -> FloatArray:
        s = np.asarray(slope, dtype=float)
        g = self.gamma
        top = 1.0 if self.phi_inf is None else self.phi_inf
        if hi is None:
            hi = top
        if lo != 0.0 or hi != top:
            return super().dF_inverse(s, lo, hi)
        ends = self.dF(np.array([0.0, top]))
        c = 1.0 - np.clip(s, np.min(ends), np.max(ends)) / self.A
        disc = np.maximum((1.0 + g) ** 2 - 3.0 * g * c, 0.0)
        return c / ((1.0 + g) + np.sqrt(disc))  # lower root of F′ = s, rationalised


class QuadraticFlux(CubicFlux):
    """The symmetric quadratic flux F = φ(1−φ) (part 2, (2.14))."""

    name = "quadratic"

    def __init__(self) -> None:
        super().__init__(0.0)
        self.params = {"A": 1.0}

    def key(self) -> tuple[Any, ...]:
        return (self.name,)


# -------------------------------------------------------------------------------------
# non-cubic members (numerical fallbacks downstream)
# -------------------------------------------------------------------------------------


class _NormalisedFlux(Flux):
    """A shape f(φ) rescaled so that max F = 1/4."""

    def _shape(self, p: FloatArray) -> FloatArray:
        raise NotImplementedError  # pragma: no cover - abstract

    def _normalise(self) -> None:
        res = optimize.minimize_scalar(
            lambda p: -float(self._shape(np.asarray(p))),
            bounds=(1e-9, 1 - 1e-9),
            method="bounded",
            options={"xatol": 1e-13},
        )
        self.A = 0.25 / float(self._shape(np.asarray(res.x)))
        self.params["A"] = self.A

    def F(self, phi: ArrayLike) -> FloatArray:
        return self.A * self._shape(np.asarray(phi, dtype=float))


class QuarticFlux(_NormalisedFlux):
    """A normalised quartic F = A φ(1−φ)(1−γφ)², γ ∈ [0, 1].

    Skewed towards φ = 0 like the cubic, non-convex with one inflexion in (φ_max, 1) for
    larger γ.  Shipped to exercise the general-flux fallbacks end to end.
    """

    name = "quartic"

    def __init__(self, gamma: float = 0.5) -> None:
        super().__init__()
        self.gamma = check_unit("gamma", gamma)
        self.params = {"gamma": self.gamma}
        self._normalise()

    def _shape(self, p: FloatArray) -> FloatArray:
        return p * (1.0 - p) * (1.0 - self.gamma * p) ** 2

    def dF(self, phi: ArrayLike) -> FloatArray:
        p = np.asarray(phi, dtype=float)
        g = self.gamma
        q = 1.0 - g * p
        return self.A * ((1.0 - 2.0 * p) * q * q - 2.0 * g * p * (1.0 - p) * q)

    def d2F(self, phi: ArrayLike) -> FloatArray:
        p = np.asarray(phi, dtype=float)
        g = self.gamma
        q = 1.0 - g * p
        return self.A * (-2.0 * q * q - 4.0 * g * (1.0 - 2.0 * p) * q + 2.0 * g * g * p * (1.0 - p))


class TunuguntlaFlux(_NormalisedFlux):
    """Tunuguntla et al. form (part 1, (1.19)), mirrored so that it skews towards φ = 0.

    F = A φ(1−φ)/(1 + (r−1)φ) with r = ŝ^a ≥ 1 (r = 1 is the quadratic). Convex.
    """

    name = "tunuguntla"

    def __init__(self, r: float = 2.0) -> None:
        super().__init__()
        rv = check_number("r", r, 1.0, 100.0)
        self.r = rv
        self.params = {"r": rv}
        self._normalise()

    def _shape(self, p: FloatArray) -> FloatArray:
        return p * (1.0 - p) / (1.0 + (self.r - 1.0) * p)

    def dF(self, phi: ArrayLike) -> FloatArray:
        p = np.asarray(phi, dtype=float)
        k = self.r - 1.0
        d = 1.0 + k * p
        return self.A * ((1.0 - 2.0 * p) * d - k * p * (1.0 - p)) / (d * d)

    def d2F(self, phi: ArrayLike) -> FloatArray:
        p = np.asarray(phi, dtype=float)
        k = self.r - 1.0
        d = 1.0 + k * p
        # F = A(p − p²)/d ; F'' = A[-2/d − 2k(1−2p)/d² + 2k²(p − p²)/d³]
        return self.A * (
            -2.0 / d - 2.0 * k * (1.0 - 2.0 * p) / d**2 + 2.0 * k * k * p * (1 - p) / d**3
        )


class CustomFlux(Flux):
    """A user-supplied flux F (and optionally F′, F″), normalised to max F = 1/4.

    Parameters
    ----------
    F, dF, d2F : callable
        Vectorised functions of φ.  Missing derivatives use finite differences.
    normalise : bool
        Rescale F so that its maximum is 1/4 (part 2 §3).
    """

    name = "custom"

    def __init__(
        self,
        F: Callable[[FloatArray], FloatArray],
        dF: Callable[[FloatArray], FloatArray] | None = None,
        d2F: Callable[[FloatArray], FloatArray] | None = None,
        *,
        normalise: bool = True,
        label: str = "custom",
    ) -> None:
        super().__init__()
        self._f, self._df, self._d2f = F, dF, d2F
        self.A = 1.0
        self.label = label
        if normalise:
            res = optimize.minimize_scalar(
                lambda p: -float(F(np.asarray(p))),
                bounds=(1e-9, 1 - 1e-9),
                method="bounded",
                options={"xatol": 1e-13},
            )
            fmax = float(F(np.asarray(res.x)))
            if not (fmax > 0 and math.isfinite(fmax)):
                raise ValueError("F must be positive on (0, 1)")
            self.A = 0.25 / fmax
        self.params = {"A": self.A}
        f0, f1 = float(F(np.asarray(0.0))), float(F(np.asarray(1.0)))
        if abs(f0) > 1e-12 or abs(f1) > 1e-12:
            raise ValueError(f"F must vanish at phi = 0 and 1 (2.13); got F(0)={f0}, F(1)={f1}")
        if self.phi_max > 0.5 + 1e-9:
            raise ValueError(f"F must peak in (0, 1/2] (part 2 §3); phi_max = {self.phi_max:.4g}")

    def F(self, phi: ArrayLike) -> FloatArray:
        return self.A * np.asarray(self._f(np.asarray(phi, dtype=float)), dtype=float)

    def dF(self, phi: ArrayLike) -> FloatArray:
        if self._df is None:
            return super().dF(phi)
        return self.A * np.asarray(self._df(np.asarray(phi, dtype=float)), dtype=float)

    def d2F(self, phi: ArrayLike) -> FloatArray:
        if self._d2f is None:
            return super().d2F(phi)
        return self.A * np.asarray(self._d2f(np.asarray(phi, dtype=float)), dtype=float)

    def key(self) -> tuple[Any, ...]:
        return (self.name, id(self._f))


# -------------------------------------------------------------------------------------
# registry
# -------------------------------------------------------------------------------------

#: Registered flux families: name → (constructor, default parameters, parameter help)
FLUXES: dict[str, tuple[Callable[..., Flux], dict[str, float]]] = {}


def register_flux(name: str, ctor: Callable[..., Flux], defaults: dict[str, float]) -> None:
    """Register a flux family under ``name`` with the default parameters for tests."""
    FLUXES[name] = (ctor, dict(defaults))


register_flux("quadratic", QuadraticFlux, {})
register_flux("cubic", CubicFlux, {"gamma": 0.9})
register_flux("quartic", QuarticFlux, {"gamma": 0.9})
register_flux("tunuguntla", TunuguntlaFlux, {"r": 2.0})


def family_params(family: str) -> tuple[str, ...]:
    """The parameter names a registered flux family takes (``()`` for the quadratic)."""
    if family not in FLUXES:
        raise ValueError(f"family must be one of {', '.join(sorted(FLUXES))}, got {family!r}")
    return tuple(sorted(FLUXES[family][1]))


def takes_gamma(family: str) -> bool:
    """Whether a registered family has the asymmetry parameter γ (cubic (3.4), quartic…)."""
    return "gamma" in family_params(family)


def resolve_flux(
    gamma: float | Flux | None = None,
    flux: Flux | None = None,
    *,
    family: str | None = None,
    r: float | None = None,
    name: str = "gamma",
) -> Flux:
    """The one flux resolver: a ``flux`` object, or a registered ``family`` with its parameters.

    Parameters
    ----------
    gamma : float or Flux, optional
        The asymmetry γ of a family that takes it (cubic (3.4) by default); a
        :class:`Flux` passed here is taken as ``flux``.
    flux : Flux, optional
        A flux object; then ``gamma``, ``family`` and ``r`` must not be given.
    family : str, optional
        A registered family (:data:`FLUXES`), ``"cubic"`` when omitted.
    r : float, optional
        The Tunuguntla ratio (families that take it).
    name : str
        The name of γ in error messages (``"kappa"`` in part 3).

    Raises
    ------
    ValueError
        Naming the parameter: a missing γ, a parameter the family does not take, both a
        flux and parameters, or a value out of its range.
    """
    if isinstance(gamma, Flux):
        if flux is not None:
            raise ValueError(f"give exactly one of {name} (a number in [0, 1]) and flux")
        gamma, flux = None, gamma
    if flux is not None:
        if not isinstance(flux, Flux):
            raise ValueError(f"flux must be a segcore.flux.Flux, got {type(flux).__name__}")
        if gamma is not None or r is not None or family is not None:
            raise ValueError(f"give exactly one of {name} (a number in [0, 1]) and flux")
        return flux
    family = "cubic" if family is None else family
    takes = family_params(family)
    given = {"gamma": gamma, "r": r}
    extra = [k for k, v in given.items() if v is not None and k not in takes]
    if extra:
        shown = ", ".join(name if k == "gamma" else k for k in extra)
        what = ", ".join(name if k == "gamma" else k for k in takes) or "no parameters"
        raise ValueError(f"flux family {family!r} takes {what}; got {shown}")
    if "gamma" in takes and gamma is None:
        raise ValueError(f"{name} is required for the {family} flux (a number in [0, 1])")
    if gamma is not None:
        gamma = check_unit(name, gamma)
    kw = {k: v for k, v in given.items() if v is not None}
    return FLUXES[family][0](**kw)


def make_flux(family: str = "cubic", **params: float) -> Flux:
    """Build a registered flux, e.g. ``make_flux("cubic", gamma=0.9)``.

    For families with a ``gamma`` parameter, ``gamma`` is accepted; other keywords that the
    family does not take are ignored only if they are ``None``.
    """
    if family not in FLUXES:
        raise ValueError(f"family must be one of {sorted(FLUXES)}, got {family!r}")
    ctor, defaults = FLUXES[family]
    kw = {k: v for k, v in params.items() if v is not None and (k in defaults)}
    unknown = {k for k, v in params.items() if v is not None and k not in defaults}
    if unknown and family != "quadratic":
        raise ValueError(f"flux family {family!r} takes {sorted(defaults)}, got {sorted(unknown)}")
    return ctor(**kw)
