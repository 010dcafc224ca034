"""Homogeneous inflow: the exact steady non-diffuse solutions of part 2 §5.

Gajjar & Gray (2014), *Asymmetric flux models for particle-size segregation in granular
avalanches*, J. Fluid Mech. 757 (part 2 of the reference), §4–5, figs 7–9.

An inflow φ(0, ψ) = φ₀ (5.1) segregates, under φ_ξ + (−S_r F(φ))_ψ = 0 (4.3), into pure small
particles below (φ = 1) and pure large particles above (φ = 0).  The three structures of
fig. 8 are built here for any :class:`~segcore.flux.Flux`:

- ``"three-shock"``: shocks AF (5.2), BF (5.3) meeting at F (5.4), then FG (5.5);
- ``"semi-shock-fan"``: semi-shock AE (5.6), fan AEFA centred at A (5.7), shock BE (5.3),
  point E (5.8), curved shock EF (5.11)/(5.12), point F (5.13), shock FG (5.5);
- ``"fan"``: as above with the fan edge AE (the φ₀ characteristic) instead of the semi-shock.

The cubic (3.4) and the quadratic (2.14) use closed forms throughout, including the
first integral (5.12) of the shock ODE (5.11).  Any other flux finds its image points by
bracketed root finding and integrates (5.11) with :func:`scipy.integrate.solve_ivp`
(dense output).  Pure inflows φ₀ = 0 and φ₀ = 1 give the uniform pure state; the named
points are then the φ₀ → 0, 1 limits of (5.4)/(5.13) and there are no feature curves.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..flux import CubicFlux, Flux, check_unit
from ..solution import Feature, Solution, line
from .homogeneous_characteristics import characteristics_factory
from .homogeneous_curves import (
    check_Sr,
    homogeneous_structure,
    phase_diagram_curves,
    resolve_flux,
    xi_F_curve,
)
from .homogeneous_fan import ef_shock, fan_inverse
from .homogeneous_geometry import STRUCTURES, nonconvex_points, shock_distances

__all__ = [
    "homogeneous",
    "homogeneous_structure",
    "phase_diagram_curves",
    "xi_F_curve",
    "STRUCTURES",
]


def _compact(a: FloatArray) -> FloatArray:
    """Drop the stride-0 (broadcast) axes of a view to length 1: same values under
    broadcasting, but numpy's contiguous loops apply (about 3× faster on a raster)."""
    a = np.asarray(a, dtype=float)
    idx = tuple(
        slice(0, 1) if (st == 0 and n > 1) else slice(None)
        for st, n in zip(a.strides, a.shape, strict=True)
    )
    return a[idx]


def _none_if_nonfinite(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def homogeneous(
    phi0: float,
    Sr: float = 1.0,
    gamma: float | None = None,
    flux: Flux | None = None,
    *,
    method: str = "auto",
    xi_end: float | None = None,
) -> Solution:
    """The exact homogeneous-inflow solution (part 2 §5) as a :class:`Solution`.

    Parameters
    ----------
    phi0 : float
        Inflow small-particle concentration φ₀ ∈ [0, 1] (5.1).
    Sr : float
        Segregation number S_r > 0 (2.19a).
    gamma : float, optional
        Cubic asymmetry γ ∈ [0, 1] (3.4).  Give exactly one of ``gamma`` and ``flux``.
    flux : Flux, optional
        Any flux of the class of part 2 §3 (e.g. ``QuarticFlux(0.9)``).
    method : {"auto", "closed", "ode"}
        How the curved shock EF is computed: ``"closed"`` uses the first integral (5.12)
        (exact for every F), ``"ode"`` integrates (5.11) with ``solve_ivp``; ``"auto"`` is
        ``"closed"`` for the cubic/quadratic and ``"ode"`` otherwise.
    xi_end : float, optional
        Make the domain reach at least this ξ > 0.  The default domain ends at 1.25 ξ_F (or
        3 ξ_E, or 1.25/S_r); features that reach the domain end (FG, the fan's far
        characteristics) and the point G follow it.  The explorer keeps its ξ axis steady
        while a slider moves by drawing every state of a drag on one window.

    Returns
    -------
    Solution
        ``problem="homogeneous"``, ``structure`` in :data:`STRUCTURES`, points A, B (and E,
        F, G where they exist), values ``xi_F``, ``psi_F``, ``xi_E``, ``psi_E``, ``phi_D``,
        ``phi_inf``, ``phi_image`` (``None`` where undefined; ``xi_F`` is ``None`` when the
        fan is infinitely wide, F′(1) = 0), features AF/BF/FG or AE/AF/BE/EF/FG.
    """
    p0 = check_unit("phi0", phi0)
    sr = check_Sr(Sr)
    fl = resolve_flux(gamma, flux)
    if method not in ("auto", "closed", "ode"):
        raise ValueError(f"method must be one of 'auto', 'closed', 'ode', got {method!r}")
    if method == "auto":
        method = "closed" if isinstance(fl, CubicFlux) else "ode"
    d = {k: float(np.asarray(v)) for k, v in shock_distances(fl, np.array(p0), sr).items()}
    structure = STRUCTURES[int(d["code"])]
    xi_max, default_end = _domain_end(d, sr, xi_end)
    pD, pinf = nonconvex_points(fl)
    values: dict[str, float | None] = {
        "phi0": p0,
        "Sr": sr,
        "phi_D": pD,
        "phi_inf": pinf,
        "phi_image": None,
        "xi_E": None,
        "psi_E": None,
        "xi_F": _none_if_nonfinite(d["xi_F"]),
        "psi_F": p0,
    }
    if structure == "three-shock":
        pts, feats, phi_fn = _three_shock(p0, d, xi_max)
        ef = None
    else:
        pts, feats, phi_fn, ef = _fan_structure(fl, sr, p0, d, xi_max, structure, method, values)
    if p0 in (0.0, 1.0):  # a pure inflow stays pure: no feature curves, φ = φ₀

        def phi_fn(xi: FloatArray, psi: FloatArray) -> FloatArray:
            return np.full(np.broadcast(xi, psi).shape, p0)

        feats = []
    params: dict[str, Any] = {
        "phi0": p0,
        "Sr": sr,
        "flux": fl.name,
        **{k: v for k, v in fl.params.items()},
        "method": method,
    }
    if gamma is not None and not isinstance(gamma, Flux):
        params["gamma"] = float(gamma)
    return Solution(
        problem="homogeneous",
        structure=structure,
        params=params,
        points=pts,
        features=feats,
        phi_fn=phi_fn,
        values=values,
        characteristics_fn=characteristics_factory(fl, sr, p0, d, ef, xi_max),
        domain=(0.0, xi_max, 0.0, 1.0),
        default_xi_end=default_end,
        flux=fl,
    )


def _domain_end(d: dict[str, float], sr: float, xi_end: float | None) -> tuple[float, float]:
    """(ξ_max of the domain, the ξ_max chosen without ``xi_end``): 1.25 ξ_F, 3 ξ_E or 1.25/S_r."""
    xi_F, xi_E = d["xi_F"], d["xi_E"]
    if math.isfinite(xi_F):
        xi_max = 1.25 * xi_F
    elif math.isfinite(xi_E):
        xi_max = 3.0 * xi_E
    else:
        xi_max = 1.25 / sr
    if xi_end is None:
        return xi_max, xi_max
    xe = float(xi_end)
    if not (math.isfinite(xe) and xe > 0.0):
        raise ValueError(f"xi_end must be a finite number > 0, got {xi_end!r}")
    return max(xi_max, xe), xi_max


def _three_shock(p0: float, d: dict[str, float], xi_max: float):
    """Points, features and φ of the three-shock structure: AF (5.2), BF (5.3), F (5.4), FG (5.5)."""
    sA, sB, xi_F = d["sA"], d["sB"], d["xi_F"]
    F_pt = (xi_F, p0)  # (5.4)
    pts = {"A": (0.0, 0.0), "B": (0.0, 1.0), "F": F_pt, "G": (xi_max, p0)}
    feats = [
        line("AF", "shock", (0.0, 0.0), F_pt),  # (5.2)
        line("BF", "shock", (0.0, 1.0), F_pt),  # (5.3)
        line("FG", "shock", F_pt, (xi_max, p0)),  # (5.5)
    ]

    def phi_fn(xi: FloatArray, psi: FloatArray) -> FloatArray:
        shape = np.broadcast(xi, psi).shape
        x = np.maximum(_compact(xi), 0.0)
        p = np.clip(_compact(psi), 0.0, 1.0)
        lower = p < np.minimum(sA * x, p0)  # below AF, or below FG: φ = 1
        upper = p > np.maximum(1.0 - sB * x, p0)  # above BF, or above FG: φ = 0
        # masks combined arithmetically (much faster than nested np.where)
        return np.broadcast_to(p0 + (1.0 - p0) * lower - p0 * upper, shape)

    return pts, feats, phi_fn


def _fan_structure(fl: Flux, sr: float, p0: float, d: dict[str, float], xi_max: float,
                   structure: str, method: str, values: dict[str, float | None]):  # fmt: skip
    """Points, features, φ and the shock EF of the fan structures (5.6)–(5.13).

    Fills the E/F entries of ``values``.
    """
    xi_F, xi_E = d["xi_F"], d["xi_E"]
    sB, c1, top, cE = d["sB"], d["c1"], d["phi_top"], d["cE"]
    values.update(xi_E=_none_if_nonfinite(xi_E), psi_E=d["psi_E"] if math.isfinite(xi_E) else None)
    if structure == "semi-shock-fan":
        values["phi_image"] = top
    ef = ef_shock(fl, sr, p0, top, xi_E, method)
    pts: dict[str, tuple[float, float]] = {"A": (0.0, 0.0), "B": (0.0, 1.0)}
    if math.isfinite(xi_E):
        pts["E"] = (xi_E, d["psi_E"])  # (5.8)
    if math.isfinite(xi_F):
        pts["F"] = (float(ef.xi_F), p0)  # (5.13), or the end of the integrated (5.11)
        pts["G"] = (xi_max, p0)
        values["xi_F"] = pts["F"][0]
    feats: list[Feature] = []
    if "E" in pts:
        kind_AE = "semi-shock" if structure == "semi-shock-fan" else "fan-edge"
        feats += [
            line("AE", kind_AE, (0.0, 0.0), pts["E"]),  # (5.6)
            line("BE", "shock", (0.0, 1.0), pts["E"]),  # (5.3)
        ]
        end = pts.get("F", (xi_max, c1 * xi_max))
        feats.append(line("AF", "fan-edge", (0.0, 0.0), end))  # (5.7) at φ = 1
        exi, epsi = ef.curve(xi_max, 301)
        feats.append(Feature("EF", "shock", exi, epsi))  # (5.12)
        if "F" in pts:
            feats.append(line("FG", "shock", pts["F"], (xi_max, p0)))  # (5.5)
    return pts, feats, _fan_phi(fl, sr, p0, top, cE, c1, sB, ef), ef


def _fan_phi(fl: Flux, sr: float, p0: float, top: float, cE: float, c1: float, sB: float,
             ef: Any):  # fmt: skip
    """Vectorised φ of the fan structures: φ = 1 below AF/FG, φ₀ in the homogeneous region,
    the fan (5.7) below EF (5.12), else φ = 0."""
    inv = fan_inverse(fl, sr, top)
    whole = isinstance(fl, CubicFlux)  # closed-form inverse: evaluate on the full array

    def phi_fn(xi: FloatArray, psi: FloatArray) -> FloatArray:
        shape = np.broadcast(xi, psi).shape
        x = np.maximum(_compact(xi), 0.0)
        p = np.clip(_compact(psi), 0.0, 1.0)
        low = p < np.minimum(c1 * x, p0)  # below the fan edge AF, or below FG: φ = 1
        hom = (p >= cE * x) & (p <= 1.0 - sB * x)  # the homogeneous region: φ₀
        fan = (p >= c1 * x) & (p < cE * x)  # inside the fan AEFA (5.7), ξ > 0 there
        if whole:
            # slopes beyond the fan top are irrelevant: clip them to cE (no overflow)
            ph, q = inv(np.minimum(p / np.maximum(x, 1e-200), cE))
            fan = fan & ef.inside(x, ph, q)  # below EF (5.12)
            return np.broadcast_to(1.0 * low + p0 * hom + ph * fan, shape)
        out = 1.0 * low + p0 * hom
        out = np.array(np.broadcast_to(out, shape))
        fan = np.broadcast_to(fan, out.shape)
        if np.any(fan):
            xb, pb = np.broadcast_arrays(x, p)
            xf = xb[fan]
            ph, q = inv(pb[fan] / xf)
            out[fan] = ph * ef.inside(xf, ph, q)  # below EF (5.12), else φ = 0
        return out

    return phi_fn
