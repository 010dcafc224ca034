"""segcore: exact and numerical solutions for particle-size segregation in dense granular flows.

The continuum theory (Gajjar & Gray 2014; van der Vaart et al. 2015; Gajjar et al. 2016)
models the small-particle concentration φ by
φ_t + ∇·(φu) − ∂_z(S_r F(φ)) = ∂_z(D_r ∂_z φ).
This package gives the flux models, velocity profiles, exact solutions (all returned through
the :class:`~segcore.solution.Solution` contract), finite-volume numerics and the cone
spreading model.  It depends only on numpy and scipy.
"""

from __future__ import annotations

from .flux import (
    FLUXES,
    CubicFlux,
    CustomFlux,
    Flux,
    QuadraticFlux,
    QuarticFlux,
    TunuguntlaFlux,
    make_flux,
    register_flux,
)
from .profiles import (
    PROFILES,
    BagnoldProfile,
    CallableProfile,
    ExponentialProfile,
    LinearProfile,
    PlugProfile,
    SampledProfile,
    VelocityProfile,
    make_profile,
    parse_profile,
    register_profile,
)
from .solution import Feature, Solution

__version__ = "0.1.0"

__all__ = [
    "FLUXES",
    "PROFILES",
    "BagnoldProfile",
    "CallableProfile",
    "CubicFlux",
    "CustomFlux",
    "ExponentialProfile",
    "Feature",
    "Flux",
    "LinearProfile",
    "PlugProfile",
    "QuadraticFlux",
    "QuarticFlux",
    "SampledProfile",
    "Solution",
    "TunuguntlaFlux",
    "VelocityProfile",
    "__version__",
    "make_flux",
    "make_profile",
    "parse_profile",
    "register_flux",
    "register_profile",
]
