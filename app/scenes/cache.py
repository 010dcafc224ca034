"""Bounded memo caches of the explorer, keyed by rounded parameters.

The cached objects are immutable results of pure functions (fluxes, profiles, exact
solutions), so sharing them between sessions is safe; the caches are bounded LRU caches,
so memory stays bounded however long the server runs.  Parameters are rounded to
:data:`DIGITS` decimals before they reach a cache, so slider noise does not defeat it.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from typing import Any

from segcore.flux import Flux, make_flux
from segcore.profiles import VelocityProfile, parse_profile

from ..controls import Controls, flux_kwargs, profile_spec

__all__ = [
    "DIGITS",
    "MAXSIZE",
    "CACHES",
    "shared_cache",
    "cache_sizes",
    "rounded",
    "cached_flux",
    "cached_profile",
    "flux_of",
    "profile_of",
    "cached_drawing_profile",
    "TabulatedInverse",
]

#: Decimals kept in cache keys (well below the sliders' steps).
DIGITS = 6
#: Entries kept by each solution cache.
MAXSIZE = 256


#: Every cache shared by the sessions of a process, by ``module.function`` (:func:`shared_cache`).
CACHES: dict[str, Any] = {}


def shared_cache(maxsize: int = MAXSIZE) -> Callable[[Callable[..., Any]], Any]:
    """``functools.lru_cache(maxsize)``, registered in :data:`CACHES` so that its fill is
    observable (:func:`cache_sizes`).  Every memo cache of the explorer is made with it."""
    if not 1 <= int(maxsize) <= 4096:
        raise ValueError(f"maxsize must be in [1, 4096], got {maxsize}")

    def wrap(fn: Callable[..., Any]) -> Any:
        cached = lru_cache(maxsize=int(maxsize))(fn)
        CACHES[f"{fn.__module__.rsplit('.', 1)[-1]}.{fn.__name__}"] = cached
        return cached

    return wrap


def rounded(x: float) -> float:
    """``x`` rounded for use as a cache key (non-numbers pass through for validation)."""
    try:
        return round(float(x), DIGITS)
    except (TypeError, ValueError):
        return x  # type: ignore[return-value]


@shared_cache(64)
def cached_flux(family: str, gamma: float) -> Flux:
    """The flux of ``family`` at γ (γ ignored by families without it)."""
    return make_flux(family, **flux_kwargs(family, gamma))


@shared_cache(64)
def cached_profile(spec: str) -> VelocityProfile:
    """A parsed velocity profile."""
    return parse_profile(spec)


class TabulatedInverse:
    """A profile whose inverse map z(ψ) is a monotone table lookup (for drawing only).

    The table is built from the exact forward map ψ(z) (4.2) on 8193 points uniform in z,
    so it is densest in ψ where u is small; linear interpolation is accurate to ~1e-7 in z,
    far below a pixel, and ~50× faster than the exact bracketed inverse.
    """

    def __init__(self, profile: VelocityProfile, n: int = 8193) -> None:
        import numpy as np

        self.profile = profile
        self._z = np.linspace(0.0, 1.0, n)
        self._psi = np.maximum.accumulate(np.asarray(profile.psi(self._z), dtype=float))

    def psi(self, z: Any) -> Any:
        return self.profile.psi(z)

    def z_of_psi(self, psi: Any) -> Any:
        import numpy as np

        return np.interp(np.asarray(psi, dtype=float), self._psi, self._z)

    def spec(self) -> str:
        return self.profile.spec()


@shared_cache(64)
def cached_drawing_profile(spec: str) -> TabulatedInverse:
    """The profile ``spec`` with a tabulated inverse, for mapping curves to (x, z)."""
    return TabulatedInverse(cached_profile(spec))


def flux_of(c: Controls) -> Flux:
    """The session's flux, from the cache."""
    return cached_flux(c.family, rounded(c.gamma))


def profile_of(c: Controls) -> VelocityProfile:
    """The session's velocity profile, from the cache."""
    return cached_profile(profile_spec(c.profile, rounded(c.alpha), rounded(c.beta)))


def cache_sizes() -> dict[str, tuple[int, int]]:
    """``{name: (entries, bound)}`` of every shared cache (for tests and diagnostics)."""
    out = {}
    for name, cached in sorted(CACHES.items()):
        info = cached.cache_info()
        out[name] = (int(info.currsize), int(info.maxsize))
    return out
