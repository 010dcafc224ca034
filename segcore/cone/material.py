"""Material model of the cone experiments: μ(I) rheology and the basal friction law.

Gajjar's thesis, part 1 (1.5)–(1.6) and part 5 (5.50), (5.57), (5.72), with the friction law
of Pouliquen & Forterre (2002) in the form used by Edwards & Gray (2014):

* μ(I) = μ₁ + (μ₂ − μ₁)/(I₀/I + 1)                        # (1.5), part 1
* I₀ = 5βd / (2𝓛√ν)                                        # (1.6b), part 1
* I_ζ = I₀ (tan ζ − tan ζ₁)/(tan ζ₂ − tan ζ)                # (5.50), part 5
* h_stop(ζ) = 𝓛[(tan ζ₂ − tan ζ₁)/(tan ζ − tan ζ₁) − 1]     # erratum 2
* h_start(ζ) = 𝓛[(tan ζ₂ − tan ζ₁)/(tan ζ − tan ζ₃) − 1]    # erratum 2

The basal friction of the depth-averaged model has three regimes (Edwards & Gray 2014):
dynamic μ_b = μ₁ + (μ₂ − μ₁)/(1 + βh/(𝓛 Fr)) for Fr ≥ β; intermediate
μ_b = (Fr/β)^κ (μ_stop(h) − μ_start(h)) + μ_start(h) for 0 ≤ Fr < β; and the static
threshold μ_start(h) = μ₃ + (μ₂ − μ₁)/(1 + h/𝓛) that a layer at rest must exceed to move.
All quantities are SI (angles in radians, lengths in metres).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .data import table_a_si

__all__ = ["G", "Material", "table_a_material"]

#: Gravitational acceleration used by the thesis (m s⁻²).
G = 9.81


@dataclass(frozen=True)
class Material:
    """Basal friction and grain parameters (Table A, part 5), SI units.

    Parameters
    ----------
    zeta, zeta1, zeta2, zeta3 : float
        Inclination ζ and the friction angles ζ₁ < ζ₃ < ζ < ζ₂ (radians).
    L : float
        Empirical length scale 𝓛 (m).
    d : float
        Grain diameter (m).
    beta : float
        Empirical constant β of the flow rule Fr = β h/h_stop.
    nu : float
        Solids volume fraction ν in (0, 1].
    g : float
        Gravity (m s⁻²).
    kappa : float
        Exponent of the intermediate friction regime (Edwards & Gray 2014 use 10⁻³).
    """

    zeta: float
    zeta1: float
    zeta2: float
    zeta3: float
    L: float
    d: float
    beta: float
    nu: float
    g: float = G
    kappa: float = 1e-3

    def __post_init__(self) -> None:
        for name in ("zeta1", "zeta2", "zeta3"):
            v = getattr(self, name)
            if not (np.isfinite(v) and 0.0 < v < np.pi / 2):
                raise ValueError(f"{name} must lie in (0°, 90°), got {np.degrees(v):.6g}°")
        if not self.zeta1 < self.zeta2:
            raise ValueError(
                f"zeta2 must exceed zeta1 = {np.degrees(self.zeta1):.6g}°, "
                f"got {np.degrees(self.zeta2):.6g}°"
            )
        if not self.zeta1 <= self.zeta3 < self.zeta2:
            raise ValueError(
                f"zeta3 must lie in [zeta1, zeta2) = [{np.degrees(self.zeta1):.6g}°, "
                f"{np.degrees(self.zeta2):.6g}°), got {np.degrees(self.zeta3):.6g}°"
            )
        lo = max(self.zeta1, self.zeta3)
        if not (np.isfinite(self.zeta) and lo < self.zeta < self.zeta2):
            raise ValueError(
                f"zeta must lie in (max(zeta1, zeta3), zeta2) = ({np.degrees(lo):.6g}°, "
                f"{np.degrees(self.zeta2):.6g}°), got {np.degrees(self.zeta):.6g}°"
            )
        for name in ("L", "d", "beta", "g"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive length/number in (0, inf), got {v}")
        if not (0.0 < self.nu <= 1.0):
            raise ValueError(f"nu must lie in (0, 1], got {self.nu}")
        if not (0.0 < self.kappa <= 1.0):
            raise ValueError(f"kappa must lie in (0, 1], got {self.kappa}")

    # -- constructors -------------------------------------------------------------------
    @classmethod
    def from_degrees(
        cls,
        zeta: float,
        zeta1: float,
        zeta2: float,
        zeta3: float,
        L_mm: float,
        d_mm: float,
        beta: float,
        nu: float,
        **kw: float,
    ) -> Material:
        """Build from angles in degrees and lengths in millimetres."""
        for name, v in (("L", L_mm), ("d", d_mm)):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive length in (0, inf) mm, got {v}")
        r = np.radians
        return cls(
            float(r(zeta)),
            float(r(zeta1)),
            float(r(zeta2)),
            float(r(zeta3)),
            L_mm * 1e-3,
            d_mm * 1e-3,
            beta,
            nu,
            **kw,
        )

    def with_(self, **changes: float) -> Material:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    # -- friction coefficients -------------------------------------------------------------
    @property
    def mu1(self) -> float:
        return float(np.tan(self.zeta1))

    @property
    def mu2(self) -> float:
        return float(np.tan(self.zeta2))

    @property
    def mu3(self) -> float:
        return float(np.tan(self.zeta3))

    @property
    def tan_zeta(self) -> float:
        return float(np.tan(self.zeta))

    @property
    def g_normal(self) -> float:
        """g cos ζ, the normal component of gravity."""
        return float(self.g * np.cos(self.zeta))

    @property
    def I0(self) -> float:
        """I₀ = 5βd/(2𝓛√ν), (1.6b) part 1."""
        return 5.0 * self.beta * self.d / (2.0 * self.L * np.sqrt(self.nu))

    def mu_of_I(self, I: np.ndarray | float) -> np.ndarray:
        """μ(I) = μ₁ + (μ₂ − μ₁) I/(I₀ + I), the form (1.5) part 1 regular at I = 0."""
        I = np.asarray(I, dtype=float)
        if np.any(I < 0):
            raise ValueError("I must be non-negative, in [0, inf)")
        return self.mu1 + (self.mu2 - self.mu1) * I / (self.I0 + I)

    def I_of_angle(self, zeta: np.ndarray | float) -> np.ndarray:
        """I_ζ = I₀ (tan ζ − μ₁)/(μ₂ − tan ζ), (5.50) part 5, for ζ in (ζ₁, ζ₂)."""
        t = self._check_angle(zeta, self.zeta1)
        return self.I0 * (t - self.mu1) / (self.mu2 - t)

    @property
    def I_zeta(self) -> float:
        """The inertial number of steady flow at the cone's inclination, (5.50)."""
        return float(self.I_of_angle(self.zeta))

    def _check_angle(self, zeta: np.ndarray | float, lo: float) -> np.ndarray:
        z = np.asarray(zeta, dtype=float)
        if np.any(~np.isfinite(z)) or np.any(z <= lo) or np.any(z >= self.zeta2):
            raise ValueError(
                f"zeta must lie in ({np.degrees(lo):.6g}°, {np.degrees(self.zeta2):.6g}°)"
            )
        return np.tan(z)

    def h_stop_of(self, zeta: np.ndarray | float) -> np.ndarray:
        """h_stop(ζ) = 𝓛[(μ₂ − μ₁)/(tan ζ − μ₁) − 1] (erratum 2), ζ in (ζ₁, ζ₂)."""
        t = self._check_angle(zeta, self.zeta1)
        return self.L * ((self.mu2 - self.mu1) / (t - self.mu1) - 1.0)

    def h_start_of(self, zeta: np.ndarray | float) -> np.ndarray:
        """h_start(ζ) = 𝓛[(μ₂ − μ₁)/(tan ζ − μ₃) − 1] (erratum 2), ζ in (ζ₃, ζ₂)."""
        t = self._check_angle(zeta, self.zeta3)
        return self.L * ((self.mu2 - self.mu1) / (t - self.mu3) - 1.0)

    @property
    def h_stop(self) -> float:
        """h_stop at the cone's inclination (m); Table A: 0.52 mm."""
        return float(self.h_stop_of(self.zeta))

    @property
    def h_start(self) -> float:
        """h_start at the cone's inclination (m); Table A: 1.09 mm."""
        return float(self.h_start_of(self.zeta))

    @property
    def U0(self) -> float:
        """U₀ = (2I_ζ/5d)√(νg cos ζ), (5.57) part 5, in m^(−1/2) s⁻¹: ū = U₀ h^(3/2)."""
        return 2.0 * self.I_zeta / (5.0 * self.d) * np.sqrt(self.nu * self.g_normal)

    @property
    def viscosity(self) -> float:
        """Depth-averaged viscosity ν of (5.72), part 5 (m^(3/2) s⁻¹)."""
        t = self.tan_zeta
        return float(
            2.0
            * self.L
            * np.sqrt(self.g)
            / (9.0 * self.beta)
            * np.sin(self.zeta)
            / np.sqrt(np.cos(self.zeta))
            * (self.mu2 - t)
            / (t - self.mu1)
        )

    # -- depth-averaged basal friction (Pouliquen & Forterre 2002) --------------------------
    def mu_stop(self, h: np.ndarray | float) -> np.ndarray:
        """μ_stop(h) = μ₁ + (μ₂ − μ₁)/(1 + h/𝓛), the inverse of h_stop(ζ)."""
        hp = np.maximum(np.asarray(h, dtype=float), 0.0)
        return self.mu1 + (self.mu2 - self.mu1) / (1.0 + hp / self.L)

    def mu_start(self, h: np.ndarray | float) -> np.ndarray:
        """μ_start(h) = μ₃ + (μ₂ − μ₁)/(1 + h/𝓛), the inverse of h_start(ζ)."""
        hp = np.maximum(np.asarray(h, dtype=float), 0.0)
        return self.mu3 + (self.mu2 - self.mu1) / (1.0 + hp / self.L)

    def mu_dynamic(self, h: np.ndarray | float, Fr: np.ndarray | float) -> np.ndarray:
        """μ₁ + (μ₂ − μ₁)/(1 + βh/(𝓛Fr)), valid for Fr ≥ β (→ μ₂ as h → 0)."""
        h = np.maximum(np.asarray(h, dtype=float), 0.0)
        Fr = np.asarray(Fr, dtype=float)
        Frs = np.maximum(Fr, 1e-300)
        return self.mu1 + (self.mu2 - self.mu1) * Frs / (Frs + self.beta * h / self.L)

    def mu_basal(self, h: np.ndarray | float, Fr: np.ndarray | float) -> np.ndarray:
        """Basal friction μ_b(h, Fr) of the three regimes (continuous in Fr).

        For Fr ≥ β the dynamic law; for 0 ≤ Fr < β the power-law interpolation
        (Fr/β)^κ (μ_stop − μ_start) + μ_start; at Fr = 0 it equals μ_start(h).
        """
        h = np.maximum(np.asarray(h, dtype=float), 0.0)
        Fr = np.abs(np.asarray(Fr, dtype=float))
        h, Fr = np.broadcast_arrays(h, Fr)
        dyn = self.mu_dynamic(h, np.maximum(Fr, self.beta))
        ratio = np.minimum(Fr / self.beta, 1.0)
        w = np.where(ratio > 0, np.power(np.maximum(ratio, 1e-300), self.kappa), 0.0)
        mst = self.mu_start(h)
        inter = w * (self.mu_stop(h) - mst) + mst
        return np.where(Fr >= self.beta, dyn, inter)

    def summary(self) -> dict[str, float]:
        """Derived numbers in the units of Table A (mm, degrees)."""
        return {
            "zeta_deg": float(np.degrees(self.zeta)),
            "I0": self.I0,
            "I_zeta": self.I_zeta,
            "U0_SI": self.U0,
            "h_stop_mm": self.h_stop * 1e3,
            "h_start_mm": self.h_start * 1e3,
            "viscosity_SI": self.viscosity,
        }


def table_a_material(**overrides: float) -> Material:
    """The material of Table A, part 5 (glass beads on the deco-bead base), SI fields.

    Keyword overrides replace fields (SI units, angles in radians).
    """
    a = table_a_si()
    m = Material(
        zeta=a["zeta"],
        zeta1=a["zeta_1"],
        zeta2=a["zeta_2"],
        zeta3=a["zeta_3"],
        L=a["L"],
        d=a["d"],
        beta=a["beta"],
        nu=a["nu"],
    )
    return m.with_(**overrides) if overrides else m
