"""Named points, feature curves and drawing characteristics of the lens-tail (fig. 10c).

Gajjar et al. (2016), J. Fluid Mech. 794 (part 4 of the reference), §2.3: points A–G, the
shocks DE, AG, GB, BC, the semi-shock EA, the fan edges CD and EF, the compression edge FG,
and the characteristic families of both fans, EAFE and FGAF.  A mixin of
:class:`~segcore.waves.lens_tail.LensTailStructure`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from .._typing import FloatArray
from ..solution import Feature
from .lens import LENS_BRANCHES, fan_rays, implicit_curve, lens_points, segment

if TYPE_CHECKING:
    from ..flux import Flux

_Curve = Callable[[FloatArray], FloatArray]  # ξ(φ) or ψ(φ) of one curve
_Fan = Callable[[FloatArray, float | FloatArray], FloatArray]  # ψ(φ, ξ) of one fan

__all__ = ["LensTailDescription"]


class LensTailDescription:
    """Points, features and characteristics of the lens-tail."""

    # set by LensTailStructure / ShockAG / LensStructure (the classes this one is mixed into)
    psi_R: float
    phi_R: float
    xi_C: float
    xi_A: float
    phi_E: float
    xi_F: float
    xi_G: float
    xi_E: float
    xi_D: float
    xi_B: float
    psi_G: float
    psi_E: float
    phi_Roo: float
    phi_G: float
    phi_B: float
    phi_Ro: float
    phi_M: float
    degenerate: bool
    flux: Flux
    ag_xi: FloatArray
    ag_psi: FloatArray
    xi_EA: _Curve
    xi_DA: _Curve
    xi_GB: _Curve
    xi_FA: _Curve
    xi_BC: _Curve
    xi_AG_left: _Curve
    psi_EA: _Curve
    phio: _Curve
    xi_upper_shock: _Curve
    psi_upper_fan: _Fan
    psi_lower_fan: _Fan

    # -- description --------------------------------------------------------------------
    def points(self) -> dict[str, tuple[float, float]]:
        pR = self.psi_R
        return {
            **lens_points(self),
            "E": (self.xi_E, self.psi_E),
            "F": (self.xi_F, pR),
            "G": (self.xi_G, self.psi_G),
        }

    def branches(self) -> dict[str, bool]:
        return {
            **LENS_BRANCHES,
            **dict.fromkeys(["E", "F", "DE", "EA", "EF", "FA", "tail-EAFE"], False),
            **dict.fromkeys(["G", "FG", "AG", "GB", "tail-FGAF"], True),
        }

    def features(self, n: int = 201) -> list[Feature]:
        pR, lo, up = self.psi_R, self.psi_lower_fan, self.psi_upper_fan
        A, C, E, F, G = (
            (self.xi_A, pR), (self.xi_C, pR), (self.xi_E, self.psi_E), (self.xi_F, pR),
            (self.xi_G, self.psi_G),
        )  # fmt: skip
        return [
            implicit_curve("DE", "shock", (0.0, self.phi_E, n), self.xi_DA, lo),
            implicit_curve("EA", "semi-shock", (self.phi_E, self.phi_R, n), self.xi_EA, lo),
            Feature("AG", "shock", self.ag_xi.copy(), self.ag_psi.copy()),
            implicit_curve("GB", "shock", (self.phi_G, self.phi_B, n), self.xi_GB, up)
            if not self.degenerate
            else segment("GB", "shock", (self.xi_G, pR), (self.xi_B, 0.0)),
            implicit_curve("BC", "shock", (self.phi_B, self.phi_R, n), self.xi_BC, up),
            segment("CD", "fan-edge", C, (self.xi_D, 0.0)),
            segment("EF", "fan-edge", E, F),
            segment("FG", "compression-edge", F, G),
            segment("FA", "boundary", F, A),
            segment("AC", "boundary", A, C),
        ]

    def characteristics(self, n: int) -> list[Feature]:
        """Rays of both fans, the EAFE and FGAF families (fig. 10c)."""
        m = max(n // 4, 3)
        pE, pR = self.phi_E, self.psi_R

        def lower_end(p: FloatArray) -> FloatArray:  # shock DE, then the semi-shock EA
            return self.xi_DA(p) if p <= pE else self.xi_EA(p)

        out = fan_rays(
            "fan-C", self.xi_C, pR, np.linspace(0.0, self.phi_R, m)[1:-1], lower_end,
            self.psi_lower_fan,
        ) + fan_rays(
            "fan-A", self.xi_A, pR, np.linspace(self.phi_R, self.phi_Roo, m)[1:-1],
            self.xi_upper_shock, self.psi_upper_fan,
        )  # fmt: skip
        for p in np.linspace(self.phi_E, self.phi_R, m)[1:-1]:
            xe, xf = float(self.xi_EA(p)), float(self.xi_FA(p))
            out.append(
                segment("tail-EAFE", "characteristic", (xe, float(self.psi_EA(p))), (xf, pR))
            )
            q = float(self.phio(p))
            xg = float(self.xi_AG_left(np.asarray(q)))
            g = (xg, pR - float(self.flux.dF(q)) * (xg - xf))
            out.append(segment("tail-FGAF", "characteristic", (xf, pR), g))
        return out

    def values(self) -> dict[str, Any]:
        return {
            "phi_R": self.phi_R,
            "phi_C": self.phi_M,  # φ_M of part 4 = φ_C of part 2 (docs/notation.md)
            "phi_D": self.phi_E,  # φ_E of part 4 (1.10b) = φ_D of part 2 (erratum 6)
            "phi_Ro": self.phi_Ro,
            "phi_Roo": self.phi_Roo,
            "phi_G": self.phi_G,
            "phi_B": self.phi_B,
            "lens_length_xi": self.xi_C - self.xi_A,
        }
