"""The explorer's shared controls: one :class:`Controls` object per browser session.

Every scene reads its parameters from the same :class:`Controls` instance, so moving γ in
one scene moves it in all of them, and the whole state round-trips through the URL
(``?gamma=0.9&phi0=0.5…``) for sharing a view as a link.

The widgets have no hard bounds (the sliders span the physical soft range of the
declarations in :mod:`segcore.params`): a value typed into a box reaches ``segcore``, which
raises a ``ValueError`` naming the parameter and its valid range, and the scene shows that
message instead of failing.  A URL value is checked against the declaration before it is
applied (:mod:`app.urlstate`).
"""

from __future__ import annotations

import param

from segcore.flux import FLUXES, Flux, make_flux
from segcore.params import PARAMETERS, Param
from segcore.profiles import VelocityProfile, parse_profile

from .params import APP_PARAMETERS, widget_param

__all__ = [
    "Controls",
    "DECLARATIONS",
    "URL_PARAMETERS",
    "flux_from",
    "profile_from",
    "profile_spec",
]

#: The declaration of every control (its widget, URL parsing and rounding derive from it).
DECLARATIONS: dict[str, Param] = {
    **{n: PARAMETERS[n] for n in
       ("gamma", "phi0", "psiA", "Sr", "Dr", "profile", "alpha", "beta", "family")},
    **{n: APP_PARAMETERS[n] for n in ("projector", "svg")},
}  # fmt: skip

#: The control parameters mirrored in the URL query string (their URL key is their name).
URL_PARAMETERS = (
    "gamma",
    "phi0",
    "psiA",
    "Sr",
    "Dr",
    "profile",
    "alpha",
    "beta",
    "family",
    "projector",
)


class Controls(param.Parameterized):
    """Parameters shared by all scenes of one session (part 2 notation).

    Each one is built by :func:`app.params.widget_param` from its declaration in
    :data:`segcore.params.PARAMETERS` (or :data:`app.params.APP_PARAMETERS` for the display
    options), listed in :data:`DECLARATIONS`.
    """

    gamma = widget_param(PARAMETERS["gamma"])
    phi0 = widget_param(PARAMETERS["phi0"])
    psiA = widget_param(PARAMETERS["psiA"])
    Sr = widget_param(PARAMETERS["Sr"])
    Dr = widget_param(PARAMETERS["Dr"])
    profile = widget_param(PARAMETERS["profile"])
    alpha = widget_param(PARAMETERS["alpha"])
    beta = widget_param(PARAMETERS["beta"])
    family = widget_param(PARAMETERS["family"])

    projector = widget_param(APP_PARAMETERS["projector"])
    svg = widget_param(APP_PARAMETERS["svg"])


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
