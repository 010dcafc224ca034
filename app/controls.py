"""The explorer's shared controls: one :class:`Controls` object per browser session.

Every scene reads its parameters from the same :class:`Controls` instance, so moving γ in
one scene moves it in all of them, and the whole state round-trips through the URL
(``?gamma=0.9&phi0=0.5…``) for sharing a view as a link.

The hard bounds of the parameters are deliberately wider than the physical ranges (the
sliders use the physical ``softbounds``): a value typed into a box or pasted into the URL
reaches ``segcore``, which raises a ``ValueError`` naming the parameter and its valid
range, and the scene shows that message instead of failing.
"""

from __future__ import annotations

from typing import Any

import param

from segcore.flux import FLUXES, Flux, make_flux
from segcore.profiles import PROFILES, VelocityProfile, parse_profile

__all__ = ["Controls", "URL_PARAMETERS", "flux_from", "profile_from", "profile_spec"]

#: The control parameters mirrored in the URL query string.
URL_PARAMETERS = (
    "gamma",
    "phi0",
    "psiA",
    "Sr",
    "profile",
    "alpha",
    "beta",
    "family",
    "projector",
)


class Controls(param.Parameterized):
    """Parameters shared by all scenes of one session (part 2 notation)."""

    gamma = param.Number(
        0.9,
        bounds=(-10.0, 10.0),
        softbounds=(0.0, 1.0),
        step=0.005,
        label="γ (flux asymmetry)",
        doc="Cubic asymmetry parameter γ of (3.4), part 2; γ > 1/2 makes −F non-convex.",
    )
    phi0 = param.Number(
        0.5,
        bounds=(-10.0, 10.0),
        softbounds=(0.0, 1.0),
        step=0.005,
        label="φ₀ (inflow concentration)",
        doc="Homogeneous inflow concentration of small particles (5.1), part 2.",
    )
    psiA = param.Number(
        0.5,
        bounds=(-10.0, 10.0),
        softbounds=(0.0, 1.0),
        step=0.005,
        label="ψ_A (interface height)",
        doc="Height of the normally graded inflow discontinuity (6.1), part 2.",
    )
    Sr = param.Number(
        0.5,
        bounds=(-100.0, 100.0),
        softbounds=(0.05, 2.0),
        step=0.01,
        label="S_r (segregation number)",
        doc="Non-dimensional segregation number S_r of (2.18), part 2; must be > 0.",
    )
    profile = param.Selector(
        default="bagnold",
        objects=list(PROFILES),
        label="Velocity profile u(z)",
        doc="Profile of the map (4.2): Bagnold (6.34), linear (2.40) part 4, exponential (6.30), plug.",
    )
    alpha = param.Number(
        0.5,
        bounds=(-10.0, 10.0),
        softbounds=(0.0, 0.99),
        step=0.01,
        label="α (linear profile: basal slip)",
        doc="Linear profile u = α + 2(1−α)z, (2.40) part 4; α ∈ [0, 1).",
    )
    beta = param.Number(
        3.3,
        bounds=(-100.0, 100.0),
        softbounds=(0.1, 20.0),
        step=0.1,
        label="β (exponential profile)",
        doc="Exponential profile u = β e^{βz}/(e^β − 1), (6.30) part 2.",
    )
    family = param.Selector(
        default="cubic",
        objects=list(FLUXES),
        label="Flux family",
        doc="Segregation flux family (part 2 §3): cubic (3.4), quadratic (2.14), …",
    )

    projector = param.Boolean(False, label="Projector mode (large fonts, thick lines)")
    svg = param.Boolean(False, label="Save plots as SVG (vector)")

    def key(self) -> tuple[Any, ...]:
        """A hashable snapshot of all values (for tests and caches)."""
        return tuple(getattr(self, p) for p in URL_PARAMETERS)


def profile_spec(profile: str, alpha: float, beta: float) -> str:
    """The ``segcore`` spelling of a profile: ``linear:0.5``, ``exponential:3.3``, ``bagnold``."""
    if profile == "linear":
        return f"linear:{alpha:.6g}"
    if profile == "exponential":
        return f"exponential:{beta:.6g}"
    return profile


def profile_from(c: Controls) -> VelocityProfile:
    """Build the velocity profile selected in ``c`` (raises ValueError on bad α/β)."""
    return parse_profile(profile_spec(c.profile, c.alpha, c.beta))


def flux_kwargs(family: str, gamma: float) -> dict[str, float]:
    """Keyword arguments of ``make_flux`` for ``family`` driven by the γ slider."""
    _, defaults = FLUXES[family]
    return {"gamma": gamma} if "gamma" in defaults else {}


def flux_from(c: Controls) -> Flux:
    """Build the flux selected in ``c`` (raises ValueError on bad γ)."""
    return make_flux(c.family, **flux_kwargs(c.family, c.gamma))
