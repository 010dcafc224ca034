"""Steady breaking size-segregation waves: the entry point and the physical map.

Gajjar et al. (2016), *Asymmetric breaking size-segregation waves in dense granular
free-surface flows*, J. Fluid Mech. 794 (part 4 of the reference), §2.

:func:`breaking_wave` builds one of the three structures of fig. 10 — the convex lens
(§2.1), the non-convex lens (§2.2) or the lens-tail (§2.3), switching at γ = 1/2 and
Γ = (5 + √5)/10 (2.39) for the cubic, and on convexity and φ_E ≶ φ_R for other fluxes — and
returns a :class:`BreakingWaveSolution`.  Because ψ(ẑ) (2.4b) is not monotone, the solution
keeps the paper's ψ together with the domain (lower, ẑ < ẑ_R, or upper) in which it is meant;
the base contract's ``phi_fn`` takes the *unfolded* coordinate ψ̃ = ψ (lower), 2ψ_R − ψ (upper),
which decreases monotonically from 0 at ẑ = 0 to 2ψ_R at ẑ = 1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from ..flux import CubicFlux, Flux, check_unit, defined, resolve_flux
from ..params import PARAMETERS
from ..profiles import LinearProfile, VelocityProfile, parse_profile
from ..solution import Feature, FrozenMap, PhysicalSolution, Solution, jsonable
from .frame import WaveFrame
from .lens import LensStructure
from .lens_tail import LensTailStructure

__all__ = ["GAMMA_TAIL", "breaking_wave", "BreakingWaveSolution", "structure_for"]


#: Γ = (5 + √5)/10 (2.39): the non-convex lens / lens-tail transition of the cubic
GAMMA_TAIL = (5.0 + math.sqrt(5.0)) / 10.0


def structure_for(flux: Flux) -> str:
    """Which structure a flux gives: convex-lens, nonconvex-lens (φ_E ≥ φ_R) or lens-tail."""
    if isinstance(flux, CubicFlux):
        g = flux.gamma
        return "convex-lens" if g <= 0.5 else ("nonconvex-lens" if g <= GAMMA_TAIL else "lens-tail")
    if flux.convex:
        return "convex-lens"
    return "nonconvex-lens" if defined(flux.phi_D, "phi_D") >= flux.phi_max else "lens-tail"


@dataclass(frozen=True, eq=False)
class BreakingWaveSolution(Solution):
    """A :class:`Solution` for a breaking wave, aware of the two branches of ψ(ẑ).

    Extra attributes: ``frame`` (:class:`~segcore.waves.frame.WaveFrame`), ``struct`` (the
    structure object with the implicit curves), ``branch`` (name → True if in the upper domain).
    ``phi_fn`` is :meth:`phi_unfolded` (set at construction).
    """

    frame: WaveFrame = field(kw_only=True)
    struct: LensStructure = field(kw_only=True)
    branch: Mapping[str, bool] = field(default_factory=dict)

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "branch", FrozenMap(self.branch))
        object.__setattr__(self, "phi_fn", self.phi_unfolded)

    def check_coordinates(self, xi: ArrayLike, psi: ArrayLike) -> None:
        """ψ is clipped onto [ψ_R, 0] by :meth:`phi` (both branches); only NaN is refused."""
        for name, v in (("xi", xi), ("psi", psi)):
            a = np.asarray(v, dtype=float)
            if a.size and np.isnan(a).any():
                raise ValueError(f"{name} must be a number, got NaN")

    # -- evaluation ---------------------------------------------------------------------
    def phi(self, xi: ArrayLike, psi: ArrayLike, upper: ArrayLike = False) -> FloatArray:
        """φ(ξ, ψ) in the lower (``upper`` False) or upper domain, vectorised."""
        # clip before broadcasting (a raster's ψ is one column)
        p = np.clip(np.asarray(psi, dtype=float), self.frame.psi_R, 0.0)
        x, p, up = np.broadcast_arrays(
            np.asarray(xi, dtype=float), p, np.asarray(upper, dtype=bool)
        )
        out = np.empty(x.shape)
        lo = ~up
        if np.any(lo):
            out[lo] = self.struct.phi_lower(x[lo], p[lo])
        if np.any(up):
            out[up] = self.struct.phi_upper(x[up], p[up])
        return np.clip(out, 0.0, 1.0)

    def phi_unfolded(self, xi: ArrayLike, s: ArrayLike) -> FloatArray:
        """φ in the unfolded coordinate ψ̃ ∈ [2ψ_R, 0] (the base ``phi_fn``)."""
        s = np.asarray(s, dtype=float)
        up = s < self.frame.psi_R
        return self.phi(xi, np.where(up, 2.0 * self.frame.psi_R - s, s), up)

    def phi_xz(self, x: ArrayLike, z: ArrayLike, profile: Any = None) -> FloatArray:
        """φ(x, z) in the wave frame; pure large above H_up, pure small below H_down."""
        f = self.frame
        x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
        # ψ(z) and the branch on the heights as given (one column for a raster), then broadcast
        inside = self.phi(f.xi_of_x(x), f.psi_of_z(z), f.upper(z))
        out = np.where(z > f.Hup, 0.0, np.where(z < f.Hdown, 1.0, inside))
        return np.array(np.broadcast_to(out, np.broadcast_shapes(x.shape, z.shape)))

    def raster(
        self,
        nx: int = 400,
        nz: int = 200,
        profile: Any = None,
        xlim: tuple[float, float] | None = None,
        *,
        max_work: float | None = None,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """φ on a regular physical (x, z) raster over z ∈ [0, 1]: (x, z, φ[nz, nx]).

        ``nx`` × ``nz`` is checked against the work budget (:mod:`segcore.budget`).
        """
        from ..budget import check_work, estimate_raster

        check_work(estimate_raster(int(nx), int(nz)), "nx and nz", max_work)
        x0, x1 = xlim if xlim is not None else self.x_range()
        x = np.linspace(x0, x1, int(nx))
        z = np.linspace(0.0, 1.0, int(nz))
        return x, z, self.phi_xz(x[None, :], z[:, None])

    def profile_at_x(
        self, x: float, n: int = 101, *, max_work: float | None = None
    ) -> dict[str, Any]:
        """φ on ``n`` heights spread evenly over z ∈ [0, 1] at the section x (the CLI's profile).

        ``x`` must be finite; ``n`` is checked against the work budget (:mod:`segcore.budget`).
        """
        from ..budget import check_work, estimate_points

        n = PARAMETERS["n"].check(n)
        x = PARAMETERS["x"].check(x)
        check_work(estimate_points(n), "n", max_work)
        z = np.linspace(0.0, 1.0, int(n))
        return {"x": float(x), "z": z, "phi": self.phi_xz(np.full_like(z, float(x)), z)}

    def x_range(self, margin: float = 0.15) -> tuple[float, float]:
        """Physical x extent of the wave plus a margin (a fraction of its length)."""
        x0, x1 = self.frame.x_of_xi(self.domain[0]), self.frame.x_of_xi(self.domain[1])
        m = margin * (x1 - x0)
        return float(x0 - m), float(x1 + m)

    # -- physical space -----------------------------------------------------------------
    def z_of(self, name: str, psi: ArrayLike) -> FloatArray:
        """Physical height of ψ values belonging to the point or feature ``name``."""
        up = self.branch.get(name.split(":")[0], False)
        return self.frame.z_of_psi(psi, up)

    def to_physical(self, profile: Any = None) -> PhysicalSolution:
        """Named points and feature curves in physical (x, z) (each on its own branch)."""
        f = self.frame
        pts = {
            k: (float(f.x_of_xi(v[0])), float(self.z_of(k, v[1]))) for k, v in self.points.items()
        }
        feats = [
            Feature(ft.name, ft.kind, f.x_of_xi(ft.xi), self.z_of(ft.name, ft.psi))
            for ft in self.features
        ]
        return PhysicalSolution(self, f.profile, pts, feats)

    def characteristics_xz(self, n: int = 20) -> list[Feature]:
        """The drawing characteristics mapped to (x, z), sampled densely along each ray."""
        f = self.frame
        out = []
        t = np.linspace(0.0, 1.0, 24)
        for c in self.characteristics(n):
            xi = c.xi[0] + t * (c.xi[-1] - c.xi[0])
            ps = c.psi[0] + t * (c.psi[-1] - c.psi[0])
            out.append(Feature(c.name, "characteristic", f.x_of_xi(xi), self.z_of(c.name, ps)))
        return out

    def to_dict(self, profile: Any = None) -> dict[str, Any]:
        out = {
            "problem": self.problem,
            "structure": self.structure,
            "params": jsonable(self.params),
            **jsonable(self.values),
            "points": {k: [float(v[0]), float(v[1])] for k, v in self.points.items()},
            "points_xz": {k: list(v) for k, v in self.to_physical().points.items()},
        }
        return out


def _as_flux(gamma: float | None, flux: Flux | None) -> Flux:
    return resolve_flux(gamma, flux)


def _as_profile(alpha: float | None, profile: VelocityProfile | str | None) -> VelocityProfile:
    if profile is not None:
        return parse_profile(profile)
    if alpha is None:
        raise ValueError("alpha (in [0, 1)) or profile must be given")
    return LinearProfile(alpha)  # validates 0 ≤ α < 1


def breaking_wave(
    gamma: float | None = None,
    alpha: float | None = None,
    Hup: float = 0.9,
    Hdown: float = 0.1,
    Sr: float = 1.0,
    *,
    flux: Flux | None = None,
    profile: VelocityProfile | str | None = None,
) -> BreakingWaveSolution:
    """The steady breaking size-segregation wave between H_down and H_up (part 4, §2).

    Parameters
    ----------
    gamma : float, optional
        Cubic asymmetry γ ∈ [0, 1] (1.5); or pass ``flux``.
    alpha : float, optional
        Basal slip of the linear profile (2.40), α ∈ [0, 1); or pass ``profile``.
    Hup, Hdown : float
        Top and bottom of the wave, 0 ≤ H_down < H_up ≤ 1.
    Sr : float
        Segregation number S_r > 0.
    flux : Flux, optional
        Any flux of the class (overrides ``gamma``).
    profile : VelocityProfile or str, optional
        Any strictly increasing u(z), or a spelling such as ``"bagnold"`` (overrides ``alpha``).

    Returns
    -------
    BreakingWaveSolution
        problem ``"breaking-wave"``, structure in {convex-lens, nonconvex-lens, lens-tail}.
    """
    F = _as_flux(gamma, flux)
    prof = _as_profile(alpha, profile)
    Hup = check_unit("Hup", Hup)
    Hdown = check_unit("Hdown", Hdown)
    if Hdown >= Hup:
        raise ValueError(f"Hdown must be < Hup (both in [0, 1]), got Hdown={Hdown:g}, Hup={Hup:g}")
    Sr = PARAMETERS["Sr"].check(Sr)
    frame = WaveFrame(prof, Hup, Hdown, Sr)
    name = structure_for(F)
    if name == "lens-tail":
        st: LensStructure = LensTailStructure(F, frame.psi_R, frame.xi_C)
    else:
        st = LensStructure(F, frame.psi_R, frame.xi_C)
        st.name = name
    pts = st.points()
    feats = st.features()
    allx = np.concatenate([ft.xi for ft in feats])
    xi0, xi1 = float(allx.min()), float(allx.max())
    values: dict[str, Any] = {
        **frame.summary(),
        **st.values(),
        "lens_length": (st.xi_C - st.xi_A) * frame.x_scale,
        "lens_length_nominal": -4.0 * frame.psi_R * frame.x_scale,
        "wave_length": (xi1 - xi0) * frame.x_scale,
        "x_scale": frame.x_scale,
    }
    params = {
        "flux": F.name,
        **{k: v for k, v in F.params.items()},
        "profile": prof.spec(),
        "Hup": Hup,
        "Hdown": Hdown,
        "Sr": Sr,
    }
    sol = BreakingWaveSolution(
        problem="breaking-wave",
        structure=st.name,
        params=params,
        points=pts,
        features=tuple(feats),
        phi_fn=None,  # phi_unfolded, set by __post_init__ (it needs the instance)
        values=values,
        characteristics_fn=st.characteristics,
        domain=(xi0, xi1, 2.0 * frame.psi_R, 0.0),
        flux=F,
        frame=frame,
        struct=st,
        branch=st.branches(),
    )
    return sol
