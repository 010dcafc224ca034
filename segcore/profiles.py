"""Downslope velocity profiles u(z) and the velocity-integrated coordinate ψ(z).

Gajjar & Gray (2014), J. Fluid Mech. 757 (part 2 of the reference): the map (4.2)
ψ = ∫₀^z u dẑ, the exponential profile (6.30) and the Bagnold profile (6.34);
Gajjar et al. (2016), J. Fluid Mech. 794 (part 4): the linear shear profile (2.40).

All profiles are non-dimensional with depth 1 and flux ψ(1) = 1, and satisfy u > 0 on
(0, 1], so that ψ is strictly increasing and z(ψ) exists.  ``z_of_psi`` is accurate to
1e-10 or better (closed forms where they exist, otherwise a vectorised bracketed solve).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import integrate, interpolate

from ._typing import FloatArray
from .flux import vbisect

__all__ = [
    "VelocityProfile",
    "LinearProfile",
    "BagnoldProfile",
    "ExponentialProfile",
    "PlugProfile",
    "SampledProfile",
    "CallableProfile",
    "PROFILES",
    "register_profile",
    "make_profile",
    "parse_profile",
]


class VelocityProfile:
    """Base class: u(z), ψ(z) of (4.2) and its inverse z(ψ), all vectorised."""

    name: str = "profile"

    def __init__(self) -> None:
        self.params: dict[str, Any] = {}

    def u(self, z: ArrayLike) -> FloatArray:
        """Downslope velocity u(z)."""
        raise NotImplementedError  # pragma: no cover - abstract

    def psi(self, z: ArrayLike) -> FloatArray:
        """ψ(z) = ∫₀^z u dẑ (4.2b)."""
        raise NotImplementedError  # pragma: no cover - abstract

    def z_of_psi(self, psi: ArrayLike) -> FloatArray:
        """The inverse map z(ψ); default is a vectorised bracketed solve to 1e-14."""
        p = np.clip(np.asarray(psi, dtype=float), 0.0, 1.0)
        return vbisect(lambda z: self.psi(z) - p, np.zeros_like(p), np.ones_like(p))

    def to_physical(self, xi: ArrayLike, psi: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Map (ξ, ψ) to physical (x, z) with x = ξ (4.2a)."""
        return np.asarray(xi, dtype=float), self.z_of_psi(psi)

    def spec(self) -> str:
        """The CLI spelling, e.g. ``linear:0.5``."""
        return self.name

    def key(self) -> tuple[Any, ...]:
        return (self.name, tuple(sorted(self.params.items())))

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.params})"


class LinearProfile(VelocityProfile):
    """Linear shear with basal slip, u = α + 2(1−α)z, 0 ≤ α < 1 (part 4, (2.40))."""

    name = "linear"

    def __init__(self, alpha: float = 0.5) -> None:
        super().__init__()
        try:
            a = float(alpha)
        except (TypeError, ValueError):
            raise ValueError(f"alpha must be a number in [0, 1), got {alpha!r}") from None
        if not (math.isfinite(a) and 0.0 <= a < 1.0):
            raise ValueError(f"alpha must lie in [0, 1), got {alpha!r}")
        self.alpha = a
        self.params = {"alpha": a}

    def u(self, z: ArrayLike) -> FloatArray:
        z = np.asarray(z, dtype=float)
        return self.alpha + 2.0 * (1.0 - self.alpha) * z

    def psi(self, z: ArrayLike) -> FloatArray:
        z = np.asarray(z, dtype=float)
        return self.alpha * z + (1.0 - self.alpha) * z * z

    def z_of_psi(self, psi: ArrayLike) -> FloatArray:
        p = np.clip(np.asarray(psi, dtype=float), 0.0, 1.0)
        a = self.alpha
        # (1−α)z² + αz − ψ = 0, positive root, rationalised (no 0/0 as α → 1)
        den = a + np.sqrt(a * a + 4.0 * (1.0 - a) * p)
        return np.where(den > 0, 2.0 * p / np.where(den > 0, den, 1.0), 0.0)

    def spec(self) -> str:
        return f"linear:{self.alpha:g}"


class BagnoldProfile(VelocityProfile):
    """Bagnold profile u = (5/3)(1 − (1−z)^{3/2}) (part 2, (6.34))."""

    name = "bagnold"

    def u(self, z: ArrayLike) -> FloatArray:
        z = np.clip(np.asarray(z, dtype=float), 0.0, 1.0)
        return (5.0 / 3.0) * (1.0 - (1.0 - z) ** 1.5)

    def psi(self, z: ArrayLike) -> FloatArray:
        z = np.clip(np.asarray(z, dtype=float), 0.0, 1.0)
        return (5.0 / 3.0) * z - (2.0 / 3.0) * (1.0 - (1.0 - z) ** 2.5)

    def z_of_psi(self, psi: ArrayLike) -> FloatArray:
        p = np.clip(np.asarray(psi, dtype=float), 0.0, 1.0)
        # ψ ~ (5/4) z² near the base: a good lower bracket; Newton polish after bisection
        z = vbisect(lambda z: self.psi(z) - p, np.zeros_like(p), np.ones_like(p), xtol=1e-13)
        for _ in range(2):
            uz = self.u(z)
            z = np.where(
                uz > 1e-12, np.clip(z - (self.psi(z) - p) / np.where(uz > 1e-12, uz, 1), 0, 1), z
            )
        return z


class ExponentialProfile(VelocityProfile):
    """Exponential profile u = β e^{βz}/(e^β − 1) (part 2, (6.30)); β → 0 is plug flow."""

    name = "exponential"

    def __init__(self, beta: float = 3.3) -> None:
        super().__init__()
        try:
            b = float(beta)
        except (TypeError, ValueError):
            raise ValueError(f"beta must be a number in (0, 50], got {beta!r}") from None
        if not (math.isfinite(b) and 0.0 < b <= 50.0):
            raise ValueError(f"beta must lie in (0, 50], got {beta!r}")
        self.beta = b
        self.params = {"beta": b}

    def u(self, z: ArrayLike) -> FloatArray:
        z = np.asarray(z, dtype=float)
        b = self.beta
        return b * np.exp(b * z) / math.expm1(b)

    def psi(self, z: ArrayLike) -> FloatArray:
        z = np.asarray(z, dtype=float)
        return np.expm1(self.beta * z) / math.expm1(self.beta)

    def z_of_psi(self, psi: ArrayLike) -> FloatArray:
        p = np.clip(np.asarray(psi, dtype=float), 0.0, 1.0)
        return np.log1p(p * math.expm1(self.beta)) / self.beta

    def spec(self) -> str:
        return f"exponential:{self.beta:g}"


class PlugProfile(VelocityProfile):
    """Plug flow u = 1, so ψ = z."""

    name = "plug"

    def u(self, z: ArrayLike) -> FloatArray:
        return np.ones_like(np.asarray(z, dtype=float))

    def psi(self, z: ArrayLike) -> FloatArray:
        return np.asarray(z, dtype=float).copy()

    def z_of_psi(self, psi: ArrayLike) -> FloatArray:
        return np.clip(np.asarray(psi, dtype=float), 0.0, 1.0).copy()


class SampledProfile(VelocityProfile):
    """A profile from samples (z_i, u_i), e.g. measured; rescaled so that ψ(1) = 1.

    u is a monotone PCHIP interpolant; ψ is its exact antiderivative.
    """

    name = "sampled"

    def __init__(self, z: ArrayLike, u: ArrayLike, *, normalise: bool = True) -> None:
        super().__init__()
        zs = np.asarray(z, dtype=float)
        us = np.asarray(u, dtype=float)
        if zs.ndim != 1 or zs.shape != us.shape or zs.size < 2:
            raise ValueError("profile samples z and u must be 1-D arrays of equal length >= 2")
        if np.any(np.diff(zs) <= 0) or zs[0] > 1e-12 or abs(zs[-1] - 1.0) > 1e-12:
            raise ValueError("profile samples z must increase strictly from 0 to 1")
        if np.any(us[1:] <= 0) or us[0] < 0 or not np.all(np.isfinite(us)):
            raise ValueError("profile samples u must be finite, >= 0 at z = 0 and > 0 above")
        self._u = interpolate.PchipInterpolator(zs, us)
        self._U = self._u.antiderivative()
        total = float(self._U(1.0))
        self._scale = 1.0 / total if normalise else 1.0
        self.params = {"n": int(zs.size)}

    def u(self, z: ArrayLike) -> FloatArray:
        return self._scale * self._u(np.clip(np.asarray(z, dtype=float), 0, 1))

    def psi(self, z: ArrayLike) -> FloatArray:
        return self._scale * self._U(np.clip(np.asarray(z, dtype=float), 0, 1))

    def key(self) -> tuple[Any, ...]:
        return (self.name, id(self))


class CallableProfile(VelocityProfile):
    """A profile from a vectorised callable u(z) > 0; ψ by Gauss–Legendre quadrature."""

    name = "callable"

    def __init__(self, u: Callable[[FloatArray], FloatArray], *, normalise: bool = True) -> None:
        super().__init__()
        self._f = u
        nodes, weights = np.polynomial.legendre.leggauss(40)
        self._nodes, self._weights = 0.5 * (nodes + 1), 0.5 * weights
        total = float(integrate.quad(lambda s: float(u(np.asarray(s))), 0, 1, epsabs=1e-14)[0])
        if not (total > 0 and math.isfinite(total)):
            raise ValueError("u(z) must be positive with a finite integral over [0, 1]")
        self._scale = 1.0 / total if normalise else 1.0

    def u(self, z: ArrayLike) -> FloatArray:
        return self._scale * np.asarray(self._f(np.asarray(z, dtype=float)), dtype=float)

    def psi(self, z: ArrayLike) -> FloatArray:
        z = np.clip(np.asarray(z, dtype=float), 0, 1)
        s = z[..., None] * self._nodes
        return (z * np.sum(self.u(s) * self._weights, axis=-1)).astype(float)

    def key(self) -> tuple[Any, ...]:
        return (self.name, id(self._f))


#: Registered profiles: name → (constructor, default parameters)
PROFILES: dict[str, tuple[Callable[..., VelocityProfile], dict[str, float]]] = {}


def register_profile(
    name: str, ctor: Callable[..., VelocityProfile], defaults: dict[str, float]
) -> None:
    """Register a parametric velocity profile under ``name``."""
    PROFILES[name] = (ctor, dict(defaults))


register_profile("linear", LinearProfile, {"alpha": 0.5})
register_profile("bagnold", BagnoldProfile, {})
register_profile("exponential", ExponentialProfile, {"beta": 3.3})
register_profile("plug", PlugProfile, {})


def make_profile(name: str = "plug", **params: float) -> VelocityProfile:
    """Build a registered profile, e.g. ``make_profile("linear", alpha=0.5)``."""
    if name not in PROFILES:
        raise ValueError(f"profile must be one of {sorted(PROFILES)}, got {name!r}")
    ctor, defaults = PROFILES[name]
    unknown = set(params) - set(defaults)
    if unknown:
        raise ValueError(f"profile {name!r} takes {sorted(defaults)}, got {sorted(unknown)}")
    return ctor(**params)


def parse_profile(spec: str | VelocityProfile | None) -> VelocityProfile:
    """Parse a CLI spelling: ``plug``, ``bagnold``, ``linear:ALPHA`` or ``exponential:BETA``."""
    if spec is None:
        return PlugProfile()
    if isinstance(spec, VelocityProfile):
        return spec
    text = str(spec).strip().lower()
    name, sep, arg = text.partition(":")
    if name not in PROFILES:
        raise ValueError(
            f"profile must be one of plug, bagnold, linear:ALPHA (0 <= ALPHA < 1), "
            f"exponential:BETA (0 < BETA <= 50); got {spec!r}"
        )
    _, defaults = PROFILES[name]
    if not defaults:
        if sep:
            raise ValueError(f"profile {name!r} takes no parameter; got {spec!r}")
        return make_profile(name)
    (pname,) = defaults
    if not sep:  # ``linear`` alone: the default parameter
        return make_profile(name)
    if not arg.strip():  # ``linear:`` with nothing after the colon is a typo, not a default
        raise ValueError(
            f"profile {name}:{pname.upper()} needs a number after the colon, got {spec!r}"
        )
    try:
        val = float(arg)
    except ValueError:
        raise ValueError(f"profile {name}:{pname.upper()} needs a number, got {spec!r}") from None
    try:
        return make_profile(name, **{pname: val})
    except ValueError as exc:  # name the option as well as the profile's parameter
        raise ValueError(f"profile {spec!r}: {exc}") from None
