"""Parameter-space curves of homogeneous inflow: fig. 8 (γ, φ₀) and fig. 9 ξ_F(φ₀), ξ_E(φ₀).

Gajjar & Gray (2014), J. Fluid Mech. 757 (part 2 of the reference), §5.4: the structure
boundaries φ₀ = φ_D(γ) (3.9) and φ₀ = φ_inf(γ) (3.5) of fig. 8, the complete-segregation
distance ξ_F (5.4)/(5.13), i.e. (5.14) for the cubic, and the intermediate distance ξ_E (5.8)
(fig. 9 and its inset).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from ..flux import Flux, check_unit, make_flux, resolve_flux
from ..params import PARAMETERS
from .homogeneous_geometry import STRUCTURES, nonconvex_points, shock_distances

__all__ = [
    "check_Sr",
    "resolve_flux",
    "homogeneous_structure",
    "phase_diagram_curves",
    "xi_F_curve",
]


def check_Sr(Sr: float) -> float:
    """S_r validated by its declaration (:data:`segcore.params.PARAMETERS`)."""
    return PARAMETERS["Sr"].check(Sr)


def homogeneous_structure(gamma: float | Flux, phi0: float) -> str:
    """The structure of fig. 8 for a cubic ``gamma`` (or any flux) and inflow φ₀.

    ``"three-shock"`` for a convex flux or φ₀ ≤ φ_D, ``"semi-shock-fan"`` for
    φ_D < φ₀ < φ_inf and ``"fan"`` for φ₀ ≥ φ_inf.
    """
    fl = resolve_flux(gamma, None)
    p0 = check_unit("phi0", phi0)
    pD, pinf = nonconvex_points(fl)
    if pD is None or pinf is None or p0 <= pD:  # both None together (a convex flux)
        return STRUCTURES[0]
    return STRUCTURES[1] if p0 < pinf else STRUCTURES[2]


def phase_diagram_curves(gammas: ArrayLike, family: str = "cubic") -> dict[str, FloatArray]:
    """The boundaries of fig. 8: φ_D(γ) (3.9) and φ_inf(γ) (3.5), NaN where −F is convex.

    Parameters
    ----------
    gammas : array_like
        Values of γ ∈ [0, 1].
    family : str
        A registered flux family with a ``gamma`` parameter (default the cubic, closed forms).

    Returns
    -------
    dict
        ``gamma``, ``phi_D``, ``phi_inf`` (arrays of the shape of ``gammas``).
    """
    g = np.atleast_1d(np.asarray(gammas, dtype=float))
    if g.size and not (np.all(np.isfinite(g)) and g.min() >= 0.0 and g.max() <= 1.0):
        raise ValueError("gamma must lie in [0, 1]")
    if family == "cubic":
        nc = g >= 0.5
        safe = np.where(nc, g, 1.0)
        phi_D = np.where(nc, (1.0 - safe) / safe, np.nan)  # (3.9)
        phi_inf = np.where(nc, (1.0 + safe) / (3.0 * safe), np.nan)  # (3.5)
    else:
        phi_D = np.full_like(g, np.nan)
        phi_inf = np.full_like(g, np.nan)
        for i, gi in enumerate(g.ravel()):  # one flux per γ (not a loop over points)
            pD, pinf = nonconvex_points(make_flux(family, gamma=float(gi)))
            if pD is not None:
                phi_D.flat[i], phi_inf.flat[i] = pD, pinf
    return {"gamma": g, "phi_D": phi_D, "phi_inf": phi_inf}


def xi_F_curve(
    phi0s: ArrayLike,
    Sr: float = 1.0,
    gamma: float | Flux | None = None,
    flux: Flux | None = None,
) -> dict[str, Any]:
    """ξ_F(φ₀) (5.4)/(5.13) — (5.14) for the cubic — and ξ_E(φ₀) (5.8): fig. 9 and inset.

    Returns
    -------
    dict
        ``phi0``, ``xi_F`` (+inf where the fan is infinitely wide), ``xi_E`` (NaN in the
        three-shock range), ``structure`` (list of names), ``phi_D`` and ``xi_F_at_phi_D``
        (the black circles of fig. 9; None for a convex flux).
    """
    fl = resolve_flux(gamma, flux)
    sr = check_Sr(Sr)
    p = np.atleast_1d(np.asarray(phi0s, dtype=float))
    if p.size and not (np.all(np.isfinite(p)) and p.min() >= 0.0 and p.max() <= 1.0):
        raise ValueError("phi0 must lie in [0, 1]")
    d = shock_distances(fl, p, sr)
    pD, _ = nonconvex_points(fl)
    xF_D = None
    if pD is not None:
        xF_D = float(shock_distances(fl, np.array([pD]), sr)["xi_F"][0])
    return {
        "phi0": p,
        "xi_F": d["xi_F"],
        "xi_E": d["xi_E"],
        "structure": [STRUCTURES[int(c)] for c in d["code"]],
        "phi_D": pD,
        "xi_F_at_phi_D": xF_D,
    }
