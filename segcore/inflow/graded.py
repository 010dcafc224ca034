"""Normally graded inflow: the exact steady non-diffuse solutions of part 2 §6.

Gajjar & Gray (2014), *Asymmetric flux models for particle-size segregation in granular
avalanches*, J. Fluid Mech. 757 (part 2 of the reference), §6, figs 10–13.

Small particles above large at the inflow (6.1) invert, under (4.3), into large above small.
The structures of fig. 11 are built for any :class:`~segcore.flux.Flux`:

- ``"convex"``: fan centred at A (6.2), points B (6.3) and C (6.4), shocks BF (6.8) and
  CF (6.6) meeting at F (6.9)–(6.10), shock FG (6.11);
- ``"nonconvex-shock"``: semi-shock AC (6.12), C from (6.13), otherwise as above;
- ``"nonconvex-semi-shock"``: shock BD to D (6.14), semi-shock DE (6.15)/(6.18) with the
  non-centred fan DEFD (6.19), shocks CE (6.6) and EF (6.20)–(6.24), F, FG.  See
  :mod:`segcore.inflow.graded_geometry` for the small-ψ_A sub-case in which DE meets AC.

Also: the transition curve (6.26) of fig. 11, the ratio ξ_C/ξ_B (6.28)–(6.29) and its
inverse (the γ estimate of §6.3).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import optimize

from .._typing import FloatArray
from ..flux import Flux, check_unit, defined, resolve_flux
from ..params import PARAMETERS
from ..solution import FrozenMap, Solution
from .graded_geometry import GradedGeometry, f_bot, f_top, structure_of

__all__ = [
    "graded",
    "graded_structure",
    "transition_curve",
    "transition_psiA",
    "ratio_xiC_xiB",
    "gamma_from_ratio",
    "GradedSolution",
    "STRUCTURES",
]

STRUCTURES = ("convex", "nonconvex-shock", "nonconvex-semi-shock")
Param = Callable[[FloatArray], tuple[FloatArray, FloatArray]]


def _flux(gamma: float | None, flux: Flux | None) -> Flux:
    return resolve_flux(gamma, flux)


def _check_Sr(Sr: float) -> float:
    return PARAMETERS["Sr"].check(Sr)


def graded_structure(psiA: float, gamma: float | None = None, flux: Flux | None = None) -> str:
    """Which of the three structures of fig. 11 occurs for (γ or flux, ψ_A)."""
    return structure_of(_flux(gamma, flux), check_unit("psiA", psiA))


def transition_psiA(gamma: float | None = None, flux: Flux | None = None) -> float | None:
    """ψ_A on the transition curve: φ_F = φ_D in (6.9); (6.26) for the cubic.

    ``None`` for convex fluxes (no transition).
    """
    f = _flux(gamma, flux)
    if f.convex:
        return None
    pD = defined(f.phi_D, "phi_D")
    fb, ft = float(f_bot(f, pD)), float(f_top(f, pD))
    return fb / (fb + ft)


def transition_curve(gammas: ArrayLike) -> FloatArray:
    """The curve (6.26) ψ_A(γ) separating fig. 11 (b) from (c); NaN for γ ≤ 1/2."""
    g = np.asarray(gammas, dtype=float)
    num = 8 * g**3 - 12 * g**2 + 6 * g - 1  # (6.26), part 2
    den = 11 * g**3 - 19 * g**2 + 11 * g - 2
    with np.errstate(divide="ignore", invalid="ignore"):
        out = num / den
    return np.where(g > 0.5, out, np.nan)


def ratio_xiC_xiB(psiA: float, gamma: float | None = None, flux: Flux | None = None) -> float:
    """ξ_C/ξ_B from (6.28) (convex) or (6.29) (non-convex).

    Note that in the sub-case where DE meets AC (small ψ_A, see
    :mod:`segcore.inflow.graded_geometry`) the solution's own ξ_C is larger than (6.13).
    """
    f = _flux(gamma, flux)
    pa = check_unit("psiA", psiA)
    if not 0.0 < pa < 1.0:
        raise ValueError(f"psiA must lie in (0, 1) for the ratio xi_C/xi_B, got {psiA!r}")
    top = 1.0 if f.convex else defined(f.phi_crit, "phi_crit")
    return -float(f.dF(0.0)) / float(f.dF(top)) * (1.0 - pa) / pa  # (6.28), (6.29)


def gamma_from_ratio(ratio: float, psiA: float, normalised: bool = False) -> float:
    """Invert (6.28)–(6.29) for the cubic: the γ giving a measured ξ_C/ξ_B at ψ_A.

    With ``normalised=True``, ``ratio`` is (ξ_C/ξ_B)/((1−ψ_A)/ψ_A) as in (6.31).  The
    normalised ratio is 1/(1−γ) ∈ [1, 2] for γ ≤ 1/2 and 4γ ∈ (2, 4] above: both monotone.
    """
    pa = check_unit("psiA", psiA)
    if not 0.0 < pa < 1.0:
        raise ValueError(f"psiA must lie in (0, 1) to estimate gamma, got {psiA!r}")
    try:
        r = float(ratio)
    except (TypeError, ValueError):
        raise ValueError(f"ratio must be a number, got {ratio!r}") from None
    scale = 1.0 if normalised else (1.0 - pa) / pa
    if not math.isfinite(r):
        raise ValueError(f"ratio must be finite, got {ratio!r}")
    rn = r / scale
    if not (1.0 - 1e-12 <= rn <= 4.0 + 1e-12):
        raise ValueError(
            f"ratio must lie in [{scale:.6g}, {4 * scale:.6g}] (gamma in [0, 1]) at "
            f"psiA={pa:g}, got {r:g}"
        )
    rn = min(max(rn, 1.0), 4.0)
    return 1.0 - 1.0 / rn if rn <= 2.0 else rn / 4.0  # (6.28) / (6.29) inverted


@dataclass(frozen=True, eq=False)
class GradedSolution(Solution):
    """A :class:`Solution` with exact parametric feature curves (for crossings)."""

    params_fn: Mapping[str, tuple[Param, float, float]] = field(default_factory=dict)
    geometry: GradedGeometry | None = None

    def phi(self, xi: ArrayLike, psi: ArrayLike) -> FloatArray:
        """φ(ξ, ψ), vectorised over broadcastable arrays; result clipped to [0, 1].

        The same values as :meth:`Solution.phi`, without materialising the broadcast
        inputs: a raster ξ[None, :], ψ[:, None] keeps its separable factors.
        """
        self.check_coordinates(xi, psi)
        x, p = np.asarray(xi, dtype=float), np.asarray(psi, dtype=float)
        if self.phi_fn is None:
            raise TypeError("GradedSolution has no phi_fn")
        out = np.asarray(self.phi_fn(x, p), dtype=float)
        if out.ndim == 0:  # a scalar, as from Solution.phi
            return np.clip(out, 0.0, 1.0)
        return np.clip(out, 0.0, 1.0, out=out)

    def crossings(self, xi: float) -> list[float]:
        """Sorted ψ at which feature curves cross the line ξ = const (exact, by root finding)."""
        out: list[float] = []
        for fn, a, b in self.params_fn.values():
            t = np.linspace(a, b, 401)
            x, p = fn(t)
            d = x - xi
            out.extend(float(v) for v in p[d == 0.0])
            for j in map(int, np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)):
                r = optimize.brentq(
                    lambda u, fn=fn: float(fn(np.array([u]))[0][0] - xi),
                    t[j],
                    t[j + 1],
                    xtol=1e-15,
                )
                out.append(float(fn(np.array([r]))[1][0]))
        return sorted(out)


def graded(
    psiA: float,
    Sr: float = 1.0,
    gamma: float | None = None,
    flux: Flux | None = None,
    *,
    xi_end: float | None = None,
) -> GradedSolution:
    """The exact normally graded inflow solution (part 2 §6) as a :class:`Solution`.

    Parameters
    ----------
    psiA : float
        Height of the inflow interface ψ_A ∈ [0, 1] (6.1).
    Sr : float
        Segregation number S_r > 0.
    gamma : float, optional
        Cubic asymmetry γ ∈ [0, 1] (used when ``flux`` is not given).
    flux : Flux, optional
        Any admissible flux (numerical fallbacks for non-cubic members).
    xi_end : float, optional
        Make the domain reach at least this ξ > 0 (the default end is 1.25 times the last
        structure distance); the features that reach the domain end (FG, the far fan edge)
        follow it.

    Returns
    -------
    GradedSolution
        ``structure`` ∈ :data:`STRUCTURES`; ``values`` xi_B, xi_C, xi_F, phi_F (and xi_D,
        psi_D, xi_E, psi_E, phi_D, phi_E, phi_C, xi_C_formula); points A–F.
    """
    f = _flux(gamma, flux)
    pa = check_unit("psiA", psiA)
    Sr = _check_Sr(Sr)
    geo = GradedGeometry(f, pa, Sr)
    from .graded_features import build_features, characteristics_factory, default_xi_end

    if xi_end is not None and not (math.isfinite(float(xi_end)) and float(xi_end) > 0.0):
        raise ValueError(f"xi_end must be a finite number > 0, got {xi_end!r}")
    feats, pfns, xi_end = build_features(geo, xi_min=xi_end)
    values: dict[str, float | None] = {
        "xi_B": geo.xi_B,
        "xi_C": geo.xi_C,
        "xi_F": geo.xi_F,
        "psi_F": geo.psi_F,
        "phi_F": geo.phi_F
        if geo.structure != "nonconvex-semi-shock"
        else (None if geo.phi_F is None else 1.0),
        "phi_C": None if f.convex else defined(f.phi_crit, "phi_crit"),
        "phi_D": geo.phi_D,
        "phi_E": geo.phi_E,
        "xi_C_formula": None if geo.uniform else geo.xi_C_formula,
    }
    for k in ("D", "E"):
        if k in geo.pts:
            values[f"xi_{k}"], values[f"psi_{k}"] = geo.pts[k]
    params: dict[str, Any] = {"psiA": pa, "Sr": Sr, "flux": f.name, **f.params}
    params["variant"] = geo.variant
    sol = GradedSolution(
        problem="graded",
        structure=geo.structure,
        params=params,
        points=dict(sorted(geo.pts.items())),
        features=tuple(feats),
        phi_fn=geo.phi,
        values=values,
        characteristics_fn=characteristics_factory(geo, _clipped(geo.phi), xi_end),
        domain=(0.0, xi_end, 0.0, 1.0),
        flux=f,
        default_xi_end=default_xi_end(geo),
        params_fn=FrozenMap(pfns),
        geometry=geo,
    )
    return sol


def _clipped(phi: Callable[[FloatArray, FloatArray], FloatArray]):
    """φ clipped to [0, 1], as :meth:`GradedSolution.phi` gives it."""
    return lambda x, p: np.clip(np.asarray(phi(x, p), dtype=float), 0.0, 1.0)
