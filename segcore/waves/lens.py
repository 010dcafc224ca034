"""The 'lens' breaking-wave structures in the velocity-integrated plane (ξ, ψ).

Gajjar et al. (2016), J. Fluid Mech. 794 (part 4 of the reference):
§2.1 the convex lens (γ ≤ 1/2 for the cubic, or any convex flux of the class) and
§2.2 the non-convex lens (1/2 < γ ≤ Γ, or any non-convex flux with φ_E ≥ φ_R).

Two centred expansion fans, CDAC about C in the lower domain (2.9) and ABCA about A in the
upper domain (2.17), bounded by the shock DA (2.15), the fan edge (convex) or semi-shock
(non-convex) AB (2.18)/(2.22), and the shock BC (2.20).  Everything is implicit in the fan
concentration φ, so the derivation holds for any flux of the class.

Coordinates: in the lower domain ψ ∈ [ψ_R, 0] falls with height, in the upper domain it rises;
every function takes the paper's ψ together with the domain it refers to.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._typing import FloatArray
from ..flux import Flux, defined
from ..solution import Feature

__all__ = ["LensStructure", "fan_phi", "fan_rays", "segment", "lens_points", "LENS_BRANCHES",
           "implicit_curve"]  # fmt: skip


#: Domain of the points and features every lens structure has: True in the upper domain.
LENS_BRANCHES = {"A": False, "B": True, "C": False, "D": False, "CD": False, "AC": False,
                 "BC": True, "fan-A": True, "fan-C": False}  # fmt: skip


def fan_phi(flux: Flux, slope: FloatArray, lo: float, hi: float) -> FloatArray:
    """Invert F′(φ) = slope on the monotone branch [lo, hi] ⊂ [0, φ_inf] (2.9), (2.17)."""
    s = np.asarray(slope, dtype=float)
    top = flux.phi_inf if flux.phi_inf is not None else 1.0
    phi = flux.dF_inverse(s, 0.0, top) if hi <= top + 1e-15 else flux.dF_inverse(s, lo, hi)
    return np.clip(phi, lo, hi)


def fan_rays(
    name: str,
    xi_apex: float,
    psi_R: float,
    phis: FloatArray,
    xi_end: Callable[[FloatArray], Any],
    psi_fan: Callable[[FloatArray, float], Any],
) -> list[Feature]:
    """Rays of a centred fan from its apex (ξ_apex, ψ_R), each ending at ξ_end(φ) (2.9), (2.17).

    ``psi_fan(φ, ξ)`` is the height of the ray of concentration φ at ξ.
    """
    out: list[Feature] = []
    for p in phis:
        xe = float(xi_end(np.asarray(p)))
        xi, psi = np.array([xi_apex, xe]), np.array([psi_R, float(psi_fan(np.asarray(p), xe))])
        out.append(Feature(name, "characteristic", xi, psi))
    return out


def segment(name: str, kind: str, a: tuple[float, float], b: tuple[float, float]) -> Feature:
    """The straight feature from the point ``a`` = (ξ, ψ) to ``b``."""
    return Feature(name, kind, np.array([a[0], b[0]]), np.array([a[1], b[1]]))


def implicit_curve(
    name: str,
    kind: str,
    phi: tuple[float, float, int],
    xi_of: Callable[[FloatArray], FloatArray],
    psi_fan: Callable[[FloatArray, FloatArray], FloatArray],
) -> Feature:
    """A shock implicit in the fan concentration: ξ(φ) on ``phi`` = (lo, hi, n), ψ of the fan."""
    p = np.linspace(*phi)
    x = xi_of(p)
    return Feature(name, kind, x, psi_fan(p, x))


def lens_points(st: Any) -> dict[str, tuple[float, float]]:
    """Named points A–D of a lens or lens-tail ``st`` in (ξ, ψ) (fig. 10)."""
    pR = st.psi_R
    return {"A": (st.xi_A, pR), "B": (st.xi_B, 0.0), "C": (st.xi_C, pR), "D": (st.xi_D, 0.0)}


class LensStructure:
    """The convex (§2.1) or non-convex (§2.2) lens for a flux of the class.

    Parameters
    ----------
    flux : Flux
        The segregation flux F.
    psi_R : float
        The transformed no-mean-flow height ψ_R < 0.
    xi_C : float
        Downstream position of the front C.
    """

    def __init__(self, flux: Flux, psi_R: float, xi_C: float) -> None:
        self.flux = flux
        self.psi_R = float(psi_R)
        F, dF = flux.F, flux.dF
        self.phi_R = float(flux.phi_max)
        self.convex = bool(flux.convex)
        # the top of the upper fan: φ = 1 (convex) or the semi-shock φ_M = 1° (1.10a)
        self.phi_top = 1.0 if self.convex else defined(flux.phi_crit, "phi_crit")
        self.name = "convex-lens" if self.convex else "nonconvex-lens"
        pR = self.psi_R
        self.xi_C = float(xi_C)
        self.F_R = float(F(self.phi_R))  # = 1/4 (2.8)
        self.xi_A = self.xi_C + pR / self.F_R  # (2.16)
        self.xi_D = self.xi_C + pR / float(dF(0.0))  # (2.10)
        self.xi_B = self.xi_A + pR / float(dF(self.phi_top))  # (2.18) / (2.22)

    # -- curves -------------------------------------------------------------------------
    def xi_DA(self, phi: FloatArray) -> FloatArray:
        """Shock DA, implicit in the fan concentration φ ∈ [0, φ_R] (2.15)."""
        F, dF = self.flux.F, self.flux.dF
        return self.xi_C + self.psi_R / (F(phi) + (1.0 - phi) * dF(phi))

    def xi_BC(self, phi: FloatArray) -> FloatArray:
        """Shock BC, implicit in φ ∈ [φ_R, φ_top] (2.20)."""
        F, dF = self.flux.F, self.flux.dF
        return self.xi_A - self.psi_R / (F(phi) - phi * dF(phi))

    def psi_lower_fan(self, phi: FloatArray, xi: float | FloatArray) -> FloatArray:
        """Height of the C-fan characteristic of concentration φ at ξ (2.9)."""
        return self.psi_R - self.flux.dF(phi) * (xi - self.xi_C)

    def psi_upper_fan(self, phi: FloatArray, xi: float | FloatArray) -> FloatArray:
        """Height of the A-fan characteristic of concentration φ at ξ (2.17)."""
        return self.psi_R - self.flux.dF(phi) * (xi - self.xi_A)

    # -- the field ----------------------------------------------------------------------
    def lower_fan(self, xi: FloatArray, psi: FloatArray) -> tuple[FloatArray, NDArray[np.bool_]]:
        """(φ of the C-fan ray through the point, mask of points right of CD: pure large)."""
        dx = self.xi_C - xi
        right = dx <= 0.0
        s = (psi - self.psi_R) / np.where(right, 1.0, dx)
        right |= s >= float(self.flux.dF(0.0))
        phi = fan_phi(self.flux, np.where(right, 0.0, s), 0.0, self.phi_R)
        return phi, right

    def upper_fan(
        self, xi: FloatArray, psi: FloatArray, top: float
    ) -> tuple[FloatArray, NDArray[np.bool_]]:
        """(φ of the A-fan ray through the point, mask of points left of the steepest ray)."""
        dx = xi - self.xi_A
        left = dx <= 0.0
        s = -(psi - self.psi_R) / np.where(left, 1.0, dx)
        left |= s < float(self.flux.dF(top))
        phi = fan_phi(self.flux, np.where(left, 0.0, s), self.phi_R, top)
        return phi, left

    def phi_lower(self, xi: FloatArray, psi: FloatArray) -> FloatArray:
        """φ in the lower domain ẑ ≤ ẑ_R."""
        phi, right = self.lower_fan(xi, psi)
        out = np.where(xi >= self.xi_DA(phi), phi, 1.0)
        return np.where(right, 0.0, out)

    def phi_upper(self, xi: FloatArray, psi: FloatArray) -> FloatArray:
        """φ in the upper domain ẑ ≥ ẑ_R."""
        phi, left = self.upper_fan(xi, psi, self.phi_top)
        out = np.where(xi <= self.xi_BC(phi), phi, 0.0)
        return np.where(left, 1.0, out)

    # -- description --------------------------------------------------------------------
    def points(self) -> dict[str, tuple[float, float]]:
        """Named points A–D in (ξ, ψ)."""
        return lens_points(self)

    def branches(self) -> dict[str, bool]:
        """Whether each point and feature lies in the upper domain."""
        return {**LENS_BRANCHES, "AB": True, "DA": False}

    def features(self, n: int = 201) -> list[Feature]:
        """Shocks DA and BC, the edges CD and AB (semi-shock when non-convex), and AC."""
        pR, lo, up = self.psi_R, self.psi_lower_fan, self.psi_upper_fan
        A, C = (self.xi_A, pR), (self.xi_C, pR)
        return [
            implicit_curve("DA", "shock", (0.0, self.phi_R, n), self.xi_DA, lo),
            implicit_curve("BC", "shock", (self.phi_R, self.phi_top, n), self.xi_BC, up),
            segment("CD", "fan-edge", C, (self.xi_D, 0.0)),
            segment("AB", "fan-edge" if self.convex else "semi-shock", A, (self.xi_B, 0.0)),
            segment("AC", "boundary", A, C),
        ]

    def characteristics(self, n: int) -> list[Feature]:
        """Rays of both fans, each ending on its shock (fig. 10a,b)."""
        m = max(n // 2, 3)
        lower = np.linspace(0.0, self.phi_R, m)[1:-1]
        upper = np.linspace(self.phi_R, self.phi_top, m)[1:-1]
        pR = self.psi_R
        return fan_rays("fan-C", self.xi_C, pR, lower, self.xi_DA, self.psi_lower_fan) + fan_rays(
            "fan-A", self.xi_A, pR, upper, self.xi_BC, self.psi_upper_fan
        )

    def values(self) -> dict[str, Any]:
        """Named scalars: φ_R, φ_C (part 4's φ_M) and φ_D (part 4's φ_E), the lens length in ξ.

        One vocabulary for every problem (docs/notation.md): the points that part 4 writes
        φ_M and φ_E are part 2's φ_C = φ_crit and φ_D = (1−γ)/γ (erratum 6).
        """
        return {
            "phi_R": self.phi_R,
            "phi_C": None if self.convex else self.phi_top,  # φ_M of part 4
            "phi_D": None if self.convex else self.flux.phi_D,  # φ_E of part 4, (1.10b)
            "lens_length_xi": self.xi_C - self.xi_A,
        }
