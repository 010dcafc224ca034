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
from numpy.typing import NDArray

from ..solution import Feature

if TYPE_CHECKING:
    from ..flux import Flux

FloatArray = NDArray[np.float64]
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
            "A": (self.xi_A, pR),
            "B": (self.xi_B, 0.0),
            "C": (self.xi_C, pR),
            "D": (self.xi_D, 0.0),
            "E": (self.xi_E, self.psi_E),
            "F": (self.xi_F, pR),
            "G": (self.xi_G, self.psi_G),
        }

    def branches(self) -> dict[str, bool]:
        return {
            "A": False,
            "B": True,
            "C": False,
            "D": False,
            "E": False,
            "F": False,
            "G": True,
            "DE": False,
            "EA": False,
            "EF": False,
            "CD": False,
            "FA": False,
            "AC": False,
            "FG": True,
            "AG": True,
            "GB": True,
            "BC": True,
            "fan-A": True,
            "fan-C": False,
            "tail-EAFE": False,
            "tail-FGAF": True,
        }

    def features(self, n: int = 201) -> list[Feature]:
        pR = self.psi_R
        p_de = np.linspace(0.0, self.phi_E, n)
        x_de = self.xi_DA(p_de)
        p_ea = np.linspace(self.phi_E, self.phi_R, n)
        x_ea = self.xi_EA(p_ea)
        p_gb = np.linspace(self.phi_G, self.phi_B, n)
        x_gb = self.xi_GB(p_gb)
        p_bc = np.linspace(self.phi_B, self.phi_R, n)
        x_bc = self.xi_BC(p_bc)
        return [
            Feature("DE", "shock", x_de, self.psi_lower_fan(p_de, x_de)),
            Feature("EA", "semi-shock", x_ea, self.psi_lower_fan(p_ea, x_ea)),
            Feature("AG", "shock", self.ag_xi.copy(), self.ag_psi.copy()),
            Feature("GB", "shock", x_gb, self.psi_upper_fan(p_gb, x_gb))
            if not self.degenerate
            else Feature("GB", "shock", np.array([self.xi_G, self.xi_B]), np.array([pR, 0.0])),
            Feature("BC", "shock", x_bc, self.psi_upper_fan(p_bc, x_bc)),
            Feature("CD", "fan-edge", np.array([self.xi_C, self.xi_D]), np.array([pR, 0.0])),
            Feature("EF", "fan-edge", np.array([self.xi_E, self.xi_F]), np.array([self.psi_E, pR])),
            Feature(
                "FG",
                "compression-edge",
                np.array([self.xi_F, self.xi_G]),
                np.array([pR, self.psi_G]),
            ),
            Feature("FA", "boundary", np.array([self.xi_F, self.xi_A]), np.array([pR, pR])),
            Feature("AC", "boundary", np.array([self.xi_A, self.xi_C]), np.array([pR, pR])),
        ]

    def characteristics(self, n: int) -> list[Feature]:
        """Rays of both fans, the EAFE and FGAF families (fig. 10c)."""
        m = max(n // 4, 3)
        out: list[Feature] = []
        for p in np.linspace(0.0, self.phi_R, m)[1:-1]:
            xe = float(self.xi_DA(p)) if p <= self.phi_E else float(self.xi_EA(p))
            out.append(
                Feature(
                    "fan-C",
                    "characteristic",
                    np.array([self.xi_C, xe]),
                    np.array([self.psi_R, float(self.psi_lower_fan(p, xe))]),
                )
            )
        for p in np.linspace(self.phi_R, self.phi_Roo, m)[1:-1]:
            xe = float(self.xi_upper_shock(np.asarray(p)))
            out.append(
                Feature(
                    "fan-A",
                    "characteristic",
                    np.array([self.xi_A, xe]),
                    np.array([self.psi_R, float(self.psi_upper_fan(p, xe))]),
                )
            )
        for p in np.linspace(self.phi_E, self.phi_R, m)[1:-1]:
            xe, xf = float(self.xi_EA(p)), float(self.xi_FA(p))
            out.append(
                Feature(
                    "tail-EAFE",
                    "characteristic",
                    np.array([xe, xf]),
                    np.array([float(self.psi_EA(p)), self.psi_R]),
                )
            )
            q = float(self.phio(p))
            xg = float(self.xi_AG_left(np.asarray(q)))
            out.append(
                Feature(
                    "tail-FGAF",
                    "characteristic",
                    np.array([xf, xg]),
                    np.array([self.psi_R, self.psi_R - float(self.flux.dF(q)) * (xg - xf)]),
                )
            )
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
