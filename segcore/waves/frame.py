"""The travelling-wave frame of a breaking size-segregation wave.

Gajjar et al. (2016), *Asymmetric breaking size-segregation waves in dense granular
free-surface flows*, J. Fluid Mech. 794 (part 4 of the reference), §1.4 and §2:
the wave speed (1.13), the wave-frame scalings (2.1), the relative velocity
û = u − u_wave and the velocity-integrated coordinates (2.4),

    ξ = x̂,   ψ(ẑ) = ∫₀^ẑ û dẑ′,

for any strictly increasing velocity profile u(z) of :mod:`segcore.profiles`.  ψ falls from 0
at ẑ = 0 to ψ_R < 0 on the no-mean-flow line ẑ = ẑ_R and rises back to 0 at ẑ = 1, so the
inverse map has a lower and an upper branch.

Physical coordinates are the non-dimensional (x, z) of the paper in the frame moving with the
wave: x = ξ (H_up − H_down)/S_r, z = H_down + ẑ (H_up − H_down).  The ξ origin is fixed by
ξ_C = −2ψ_R, so that the lens of length −4ψ_R (2.16)/(2.21) is centred on x = 0.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize

from .._typing import FloatArray
from ..profiles import LinearProfile, VelocityProfile

__all__ = ["WaveFrame"]


class WaveFrame:
    """Scalings (2.1) and the map (2.4) for a wave between ``Hdown`` and ``Hup``.

    Parameters
    ----------
    profile : VelocityProfile
        A strictly increasing u(z) on [0, 1] (plug flow has no breaking wave).
    Hup, Hdown : float
        Heights of the top and bottom of the wave, 0 ≤ H_down < H_up ≤ 1.
    Sr : float
        Segregation number S_r > 0.
    """

    def __init__(self, profile: VelocityProfile, Hup: float, Hdown: float, Sr: float) -> None:
        self.profile = profile
        self.Hup = float(Hup)
        self.Hdown = float(Hdown)
        self.Sr = float(Sr)
        self.dH = self.Hup - self.Hdown
        P = profile.psi
        # (1.13): u_wave = (1/ΔH) ∫ u dz
        self.u_wave = float((P(self.Hup) - P(self.Hdown)) / self.dH)
        self._P0 = float(P(self.Hdown))
        uu = np.asarray(profile.u(np.linspace(self.Hdown, self.Hup, 257)), dtype=float)
        if not np.all(np.diff(uu) > 0.0):
            raise ValueError(
                f"profile must give a strictly increasing u(z) on [Hdown, Hup] for a breaking "
                f"wave; {profile.spec()} does not"
            )
        if isinstance(profile, LinearProfile):
            self.z_R = 0.5 * (self.Hup + self.Hdown)  # (2.42): ẑ_R = 1/2
        else:
            self.z_R = float(
                optimize.brentq(
                    lambda z: float(profile.u(z)) - self.u_wave, self.Hdown, self.Hup, xtol=1e-15
                )
            )
        self.zhat_R = (self.z_R - self.Hdown) / self.dH
        self.psi_R = float(self.psi_of_z(self.z_R))
        self.x_scale = self.dH / self.Sr  # x = ξ ΔH / S_r (2.1b)
        self.xi_C = -2.0 * self.psi_R

    # -- maps ---------------------------------------------------------------------------
    def uhat(self, z: ArrayLike) -> FloatArray:
        """Relative velocity û = u(z) − u_wave (§2)."""
        return np.asarray(self.profile.u(np.asarray(z, dtype=float)), dtype=float) - self.u_wave

    def psi_of_z(self, z: ArrayLike) -> FloatArray:
        """ψ of a physical height z in [H_down, H_up] (2.4b); heights outside are clipped."""
        zc = np.clip(np.asarray(z, dtype=float), self.Hdown, self.Hup)
        P = np.asarray(self.profile.psi(zc), dtype=float)
        return (P - self._P0 - self.u_wave * (zc - self.Hdown)) / self.dH

    def upper(self, z: ArrayLike) -> NDArray[np.bool_]:
        """True above the no-mean-flow line z_R (the upper domain)."""
        return np.asarray(z, dtype=float) > self.z_R

    def z_of_psi(self, psi: ArrayLike, upper: ArrayLike) -> FloatArray:
        """Physical height on the lower (``upper`` False) or upper branch of ψ(z)."""
        p = np.clip(np.asarray(psi, dtype=float), self.psi_R, 0.0)
        up = np.broadcast_to(np.asarray(upper, dtype=bool), p.shape)
        if isinstance(self.profile, LinearProfile):
            # (2.43): ψ = (1−α)ΔH (ẑ² − ẑ); ẑ = (1 ± √(1 + 4ψ/((1−α)ΔH)))/2
            k = (1.0 - self.profile.alpha) * self.dH
            root = np.sqrt(np.clip(1.0 + 4.0 * p / k, 0.0, 1.0))
            zh = np.where(up, 0.5 * (1.0 + root), 0.5 * (1.0 - root))
            return np.where(p == self.psi_R, self.z_R, self.Hdown + zh * self.dH)
        z = self._z_table(p, up)
        # exactly on the no-mean-flow line (points A, C, F): ψ − ψ_R ~ (z − z_R)² is ill-posed
        return np.where(p == self.psi_R, self.z_R, z)

    # -- the tabulated inverse ------------------------------------------------------------
    def _table(self) -> tuple[FloatArray, FloatArray]:
        """Monotone table of z against s = ±√(ψ − ψ_R) (− below z_R, + above).

        Near z_R, ψ − ψ_R ≈ ½ψ″(z_R)(z − z_R)², so z(s) is smooth through s = 0 while z(ψ)
        has a square-root branch point there: linear interpolation in s is accurate to
        ~1e-7 and two Newton steps on ψ(z) (2.4b) take it to rounding.
        """
        tab = getattr(self, "_tab", None)
        if tab is None:
            n = self.N_TABLE
            zl = self.Hdown + (self.z_R - self.Hdown) * np.linspace(0.0, 1.0, n)
            zu = self.z_R + (self.Hup - self.z_R) * np.linspace(0.0, 1.0, n)[1:]
            z = np.concatenate([zl, zu])
            d = np.maximum(np.asarray(self.psi_of_z(z), dtype=float) - self.psi_R, 0.0)
            s = np.sqrt(d) * np.where(z > self.z_R, 1.0, -1.0)
            s[n - 1] = 0.0
            tab = (np.maximum.accumulate(s), z)
            self._tab = tab
        return tab

    #: Points per branch of the table behind :meth:`z_of_psi` (general profiles).
    N_TABLE = 2049

    def _z_table(self, p: FloatArray, up: NDArray[np.bool_]) -> FloatArray:
        """z(ψ) from the table plus Newton polishing, each point kept on its branch."""
        s_tab, z_tab = self._table()
        sgn = np.where(up, 1.0, -1.0)
        s = sgn * np.sqrt(np.maximum(p - self.psi_R, 0.0))
        z = np.interp(s, s_tab, z_tab)
        lo = np.where(up, self.z_R, self.Hdown)
        hi = np.where(up, self.Hup, self.z_R)
        for _ in range(2):
            # (2.4b): dψ/dz = û/ΔH; skip the step where it is not small against z − z_R
            d = self.uhat(z) / self.dH
            r = np.asarray(self.psi_of_z(z), dtype=float) - p
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.where(d != 0.0, r / d, 0.0)
            ok = np.abs(step) < 0.25 * np.abs(z - self.z_R)
            z = np.clip(np.where(ok, z - step, z), lo, hi)
        return z

    def x_of_xi(self, xi: ArrayLike) -> FloatArray:
        """Physical downstream distance x in the wave frame (2.1b)."""
        return np.asarray(xi, dtype=float) * self.x_scale

    def xi_of_x(self, x: ArrayLike) -> FloatArray:
        """ξ = x S_r / ΔH (2.1b)."""
        return np.asarray(x, dtype=float) / self.x_scale

    def t_of_that(self, that: ArrayLike) -> FloatArray:
        """Non-dimensional time t from the wave-frame time t̂ = S_r t/ΔH (2.1a)."""
        return np.asarray(that, dtype=float) * self.x_scale

    def summary(self) -> dict[str, float | None]:
        """u_wave, z_R and ψ_R as a dict."""
        return {
            "u_wave": self.u_wave,
            "z_R": self.z_R,
            "psi_R": self.psi_R,
            "zhat_R": self.zhat_R,
            "lens_length": -4.0 * self.psi_R * self.x_scale if math.isfinite(self.psi_R) else None,
        }
