"""Named finite-volume schemes: the reconstruction, the SSP step and the CFL limit.

A scheme name is ``"godunov"`` (first order), ``"muscl-<limiter>"`` with an optional
``"-rk3"`` suffix (SSP-RK(3,3) instead of SSP-RK(2,2)), or ``"hancock-minmod"``, the
one-step MUSCL–Hancock scheme.  The CFL limit is the one that keeps 0 ≤ φ ≤ 1: 1 for the
first-order scheme, 1/2 for MUSCL with a TVD limiter and SSP Runge–Kutta; MUSCL–Hancock has
no such proof and is limited to the CFL numbers at which the stress tests confirm the bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .muscl import LIMITERS

__all__ = ["Scheme", "parse_scheme", "SCHEME_NAMES", "DEFAULT_SCHEME", "check_cfl"]

DEFAULT_SCHEME = "muscl-vanleer"


@dataclass(frozen=True)
class Scheme:
    """A resolved scheme: limiter, time integrator, CFL limit and default CFL."""

    name: str
    limiter: str
    rk: str
    cfl_max: float
    cfl_default: float

    @property
    def order(self) -> int:
        return 1 if self.limiter == "none" else 2


#: Every accepted scheme name.
SCHEME_NAMES = (
    ["godunov"]
    + [f"muscl-{lim}{suf}" for lim in LIMITERS if lim != "none" for suf in ("", "-rk3")]
    + ["hancock-minmod"]
)
#: MUSCL–Hancock is offered with the minmod limiter only: with van Leer or MC slopes it
#: undershoots (φ ≈ −3e-4 at CFL 0.9 on homogeneous inflow γ = 0.9) and at CFL 1 its L1
#: error stalls under refinement; with minmod the bounds hold in the stress tests up to 1.
HANCOCK_CFL_MAX = 1.0


def parse_scheme(name: str) -> Scheme:
    """Resolve a scheme name; ``ValueError`` lists the valid names."""
    if name == "godunov":
        return Scheme("godunov", "none", "euler", 1.0, 0.9)
    if isinstance(name, str) and name.startswith("muscl-"):
        rest = name[len("muscl-") :]
        rk = "ssprk2"
        if rest.endswith("-rk3"):
            rest, rk = rest[: -len("-rk3")], "ssprk3"
        if rest in LIMITERS and rest != "none":
            return Scheme(name, rest, rk, 0.5, 0.45)
    if name == "hancock-minmod":
        return Scheme(name, "minmod", "hancock", HANCOCK_CFL_MAX, 0.9)
    raise ValueError(f"scheme must be one of {', '.join(SCHEME_NAMES)}, got {name!r}")


def check_cfl(cfl: float | None, scheme: Scheme) -> float:
    """The CFL number to use: the default, or ``cfl`` checked against (0, cfl_max]."""
    if cfl is None:
        return scheme.cfl_default
    try:
        c = float(cfl)
    except (TypeError, ValueError):
        raise ValueError(f"cfl must be a number in (0, {scheme.cfl_max:g}], got {cfl!r}") from None
    if not (math.isfinite(c) and 0.0 < c <= scheme.cfl_max):
        raise ValueError(
            f"cfl must lie in (0, {scheme.cfl_max:g}] for scheme {scheme.name!r}, got {cfl!r}"
        )
    return c
