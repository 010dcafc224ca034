"""Particle paths and recirculation times through a breaking size-segregation wave.

Gajjar et al. (2016), J. Fluid Mech. 794 (part 4 of the reference), §3.  The particle
paths (3.3), dψ/dξ = F/(1−φ) (large) and −F/φ (small), are combined with each family of
characteristics by the chain rule, as in (2.12)–(2.14):

- centred fans about C (lower) and A (upper): (F + (1−φ)F′)(ξ − X) (large) or
  (F − φF′)(ξ − X) (small) is constant along a path, (3.5), (3.8), (3.10), (3.13), (3.15),
  (3.16), (3.25), (3.31);
- the tail EAFE/FGAF, whose characteristics of concentration φ° are parametrised by the
  semi-shock concentration c ∈ [φ_E, φ_R]: (G ξ)′ = G′ ξ_FA + κ F′(φ°) ξ_FA′ with
  G = F(φ°) − φ° F′(φ°), κ = −φ° (small) or G = F + (1−φ°)F′, κ = 1 − φ° (large), so
  ξ = ξ_C + (G(c₀)(ξ₀ − ξ_C) + H(c) − H(c₀))/G(c) — (3.19), (3.23), (3.27), (3.30), with the
  closed forms g₁…g₄ (3.20), (3.28) for the cubic and a quadrature of H otherwise.

The characteristics of EAFE and FGAF are the same lines in (ξ, ψ), so a path that crosses the
no-mean-flow line FA retraces its curve in (ξ, ψ) on the other branch of ψ(z).
Outside the wave the particles move horizontally (their species' pure phase).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._typing import FloatArray
from .breaking import BreakingWaveSolution
from .path_pieces import SPECIES, Piece, machinery

__all__ = [
    "ParticlePath",
    "particle_path",
    "particle_paths",
    "recirculation_times",
    "critical_heights",
    "entry_range",
    "default_x_start",
]


@dataclass
class ParticlePath:
    """One particle path in the wave frame.

    Attributes
    ----------
    species : str
        ``"large"`` or ``"small"``.
    z_enter, z_exit : float
        Physical entry and exit heights.
    psi_enter, psi_exit : float
        The same in ψ.
    recirculation_time : float
        Non-dimensional time t (2.1a) from the start line back to it.
    regions : list of str
        Parts visited in order (``"lens"``, ``"tail"``).
    x, z : ndarray
        The path in physical coordinates, from the start line back to it.
    xi, psi, upper : ndarray
        The same in (ξ, ψ) with the domain flag.
    """

    species: str
    z_enter: float
    z_exit: float
    psi_enter: float
    psi_exit: float
    recirculation_time: float
    regions: list[str]
    x: FloatArray
    z: FloatArray
    xi: FloatArray = field(repr=False, default_factory=lambda: np.empty(0))
    psi: FloatArray = field(repr=False, default_factory=lambda: np.empty(0))
    upper: NDArray[np.bool_] = field(repr=False, default_factory=lambda: np.empty(0, bool))
    x_start: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (the CLI's ``paths`` entries)."""
        return {
            "z_enter": self.z_enter,
            "z_exit": self.z_exit,
            "psi_enter": self.psi_enter,
            "psi_exit": self.psi_exit,
            "recirculation_time": self.recirculation_time,
            "regions": list(self.regions),
            "x": self.x,
            "z": self.z,
        }


# -------------------------------------------------------------------------------------
# public API
# -------------------------------------------------------------------------------------


def entry_range(sol: BreakingWaveSolution, species: str) -> tuple[float, float]:
    """Open interval of physical entry heights: (z_R, H_up) small, (H_down, z_R) large."""
    fr = sol.frame
    return (fr.z_R, fr.Hup) if species == "small" else (fr.Hdown, fr.z_R)


def default_x_start(sol: BreakingWaveSolution, species: str) -> float:
    """A start line just outside the wave: upstream for small, downstream for large.

    The margin is 10 % of the wave length.  At γ = 1 (ξ_F = −∞, unbounded tail) the upstream
    end is replaced by x_A − 2(x_end − x_A), so the small-particle default is the finite
    x_A − 2.3(x_end − x_A), inside the tail (−0.8334 for the fig. 16 case).
    """
    x0, x1 = sol.frame.x_of_xi(sol.domain[0]), sol.frame.x_of_xi(sol.domain[1])
    if not np.isfinite(x0):
        x0 = sol.frame.x_of_xi(sol.struct.xi_A) - 2.0 * (x1 - sol.frame.x_of_xi(sol.struct.xi_A))
    m = 0.1 * (x1 - x0)
    return float(x0 - m) if species == "small" else float(x1 + m)


def _check(sol: BreakingWaveSolution, species: str, z: float, x_start: float | None) -> float:
    if species not in SPECIES:
        raise ValueError(f"species must be 'large' or 'small', got {species!r}")
    lo, hi = entry_range(sol, species)
    try:
        zf = float(z)
    except (TypeError, ValueError):
        raise ValueError(
            f"z_enter must be a number in ({lo:.6g}, {hi:.6g}) for {species} particles"
        ) from None
    if not (lo < zf < hi):
        raise ValueError(
            f"z_enter must lie in ({lo:.6g}, {hi:.6g}) for {species} particles "
            f"({'above' if species == 'small' else 'below'} z_R = {sol.frame.z_R:.6g}), got {z!r}"
        )
    xs = default_x_start(sol, species) if x_start is None else float(x_start)
    fr = sol.frame
    if not np.isfinite(xs):
        raise ValueError(
            f"x_start must be a finite number, got {x_start!r} (at gamma = 1 the tail is "
            "unbounded, xi_F = -inf, and a path from x = -inf takes an infinite time)"
        )
    if species == "small":
        edge = fr.x_of_xi(sol.domain[0])
        x_A = fr.x_of_xi(sol.struct.xi_A)
        if machinery(sol).tail and xs < x_A:
            return xs  # upstream of F, or a start line inside the tail (any x < x_A at γ = 1)
        if not xs <= edge:
            raise ValueError(
                f"x_start must be <= {edge:.6g} (upstream of the wave) for small particles, "
                f"got {x_start!r}"
            )
    else:
        edge = fr.x_of_xi(sol.domain[1])
        if not xs >= edge:
            raise ValueError(
                f"x_start must be >= {edge:.6g} (downstream of the wave) for large particles, got {x_start!r}"
            )
    return xs


def _time(fr, xi: FloatArray, z: FloatArray, w: FloatArray) -> float:
    """t̂ = ∫ (û dξ + ŵ dẑ)/(û² + ŵ²) along a sampled path (midpoint rule)."""
    zh = (z - fr.Hdown) / fr.dH
    dxi, dzh = np.diff(xi), np.diff(zh)
    zm = 0.5 * (z[1:] + z[:-1])
    u = fr.uhat(zm)
    wm = 0.5 * (w[1:] + w[:-1])
    den = u * u + wm * wm
    ok = den > 0
    return float(np.sum(np.where(ok, (u * dxi + wm * dzh) / np.where(ok, den, 1.0), 0.0)))


def particle_path(
    sol: BreakingWaveSolution,
    species: str,
    z_enter: float,
    x_start: float | None = None,
    n: int = 200,
) -> ParticlePath:
    """The path of one particle entering at height ``z_enter`` (part 4 §3).

    Parameters
    ----------
    sol : BreakingWaveSolution
        The wave.
    species : {"large", "small"}
        Large particles start downstream in the lower domain, small upstream in the upper.
    z_enter : float
        Physical start height, in (z_R, H_up) for small or (H_down, z_R) for large.
    x_start : float, optional
        The start (and finish) line; default just outside the wave.
    n : int
        Samples per piece inside the wave.
    """
    xs = _check(sol, species, z_enter, x_start)
    m = machinery(sol)
    fr = sol.frame
    upper_in = species == "small"
    psi_e = float(fr.psi_of_z(z_enter))
    xi_s = float(fr.xi_of_x(xs))
    pieces = m.small(psi_e, n, xi_s) if species == "small" else m.large(psi_e, n)
    # outside: horizontal in the species' own pure phase
    first, last = pieces[0], pieces[-1]
    pure = 1.0 if species == "small" else 0.0
    pieces.insert(
        0,
        Piece(
            "outside",
            np.array([xi_s, first.xi[0]]),
            np.array([psi_e, psi_e]),
            upper_in,
            np.array([pure, pure]),
        ),
    )
    psi_x = float(last.psi[-1])
    pieces.append(
        Piece(
            "outside",
            np.array([last.xi[-1], xi_s]),
            np.array([psi_x, psi_x]),
            not upper_in,
            np.array([pure, pure]),
        )
    )
    t_hat = 0.0
    xi_all, psi_all, up_all, z_all = [], [], [], []
    # one inversion z(ψ) for the whole path (each point on its branch)
    sizes = np.cumsum([pc.psi.size for pc in pieces])[:-1]
    z_cat = fr.z_of_psi(
        np.concatenate([pc.psi for pc in pieces]),
        np.concatenate([np.full(pc.psi.shape, pc.upper) for pc in pieces]),
    )
    z_parts = np.split(z_cat, sizes)
    z_parts[0][:] = float(z_enter)  # the start height itself (exact, not re-inverted)
    for pc, z in zip(pieces, z_parts, strict=True):
        if pc.region == "outside":
            u = float(fr.uhat(z[0]))
            t_hat += abs((pc.xi[-1] - pc.xi[0]) / u) if u != 0 else np.inf
        else:
            t_hat += _time(fr, pc.xi, z, m.v(species, pc.phi))
        xi_all.append(pc.xi)
        psi_all.append(pc.psi)
        up_all.append(np.full(pc.xi.shape, pc.upper))
        z_all.append(z)
    regions: list[str] = []
    for pc in pieces[1:-1]:
        if not regions or regions[-1] != pc.region:
            regions.append(pc.region)
    xi = np.concatenate(xi_all)
    z = np.concatenate(z_all)
    return ParticlePath(
        species=species,
        z_enter=float(z_enter),
        z_exit=float(z_all[-1][-1]),
        psi_enter=psi_e,
        psi_exit=psi_x,
        recirculation_time=float(fr.t_of_that(t_hat)),
        regions=regions,
        x=fr.x_of_xi(xi),
        z=z,
        xi=xi,
        psi=np.concatenate(psi_all),
        upper=np.concatenate(up_all),
        x_start=xs,
    )


def particle_paths(
    sol: BreakingWaveSolution, species: str, z_enter, x_start: float | None = None, n: int = 200
) -> list[ParticlePath]:
    """:func:`particle_path` for each entry height."""
    return [particle_path(sol, species, float(z), x_start, n) for z in np.atleast_1d(z_enter)]


def recirculation_times(
    sol: BreakingWaveSolution, species: str, z_enter, x_start: float | None = None, n: int = 120
) -> tuple[FloatArray, FloatArray]:
    """Recirculation times and exit heights over entry heights (fig. 16)."""
    paths = particle_paths(sol, species, z_enter, x_start, n)
    return (np.array([p.recirculation_time for p in paths]), np.array([p.z_exit for p in paths]))


def critical_heights(sol: BreakingWaveSolution) -> dict[str, float | None]:
    """Ψ*_E^s, Ψ*_A^s (small) and Ψ*_A^l (large) with their physical heights (figs 14–15).

    For the lens structures only Ψ*_A^l = 0 is defined (every large particle crosses AC).
    They are entry heights upstream of F (small) or downstream of the wave (large).  At γ = 1
    (ξ_F = −∞) the small-particle values are the γ → 1⁻ limits (Ψ*_E^s = 0, Z*_E^s = H_up).
    """
    st, fr = sol.struct, sol.frame
    m = machinery(sol)
    out: dict[str, float | None] = {
        "Psi_E_small": None,
        "Psi_A_small": None,
        "Z_E_small": None,
        "Z_A_small": None,
    }
    psi_al = st.psi_R + (st.xi_C - st.xi_A) * st.F_R  # (3.24)
    out["Psi_A_large"] = float(psi_al)
    out["Z_A_large"] = float(fr.z_of_psi(psi_al, False))
    if not m.tail:
        return out
    lt = m.lt  # the tail curves exist only on the lens-tail
    if float(sol.flux.dF(1.0)) == 0.0:
        # γ = 1 (F′(1) = 0, ξ_F = −∞): the γ → 1⁻ limits.  G → B and E → D, so the path
        # through E enters at the top, Ψ*_E^s → 0; the path through A is traced back along
        # the tail to c → φ_E, where ψ tends to its limit linearly in c − φ_E (Richardson).
        out["Psi_E_small"] = 0.0
        out["Z_E_small"] = float(fr.Hup)
        K = float(m.Gt("small", lt.phi_R) * (lt.xi_A - lt.xi_C) - m.H("small", lt.phi_R))
        c = lt.phi_E + np.array([1e-6, 2e-6])
        ps = m.tail_psi(c, m.tail_xi("small", K, c))
        psi_as = float(2.0 * ps[0] - ps[1])
        out["Psi_A_small"] = psi_as
        out["Z_A_small"] = float(fr.z_of_psi(psi_as, True))
        return out
    # small path through E: back through the C-fan and the A-fan to GB
    Kc = (lt.xi_E - lt.xi_C) * float(m.G("small", lt.phi_E))
    xi_ac = lt.xi_C + Kc / lt.F_R
    Ka = (xi_ac - lt.xi_A) * lt.F_R
    pg = m.first_root(lambda p: lt.xi_A + Ka / m.G("small", p) - lt.xi_GB(p), lt.phi_B, lt.phi_G)
    if pg is not None:
        out["Psi_E_small"] = float(m._psi_GB(np.asarray(pg)))
        out["Z_E_small"] = float(fr.z_of_psi(out["Psi_E_small"], True))
    # small path through A: the tail path with ξ(φ_R) = ξ_A, traced back to FG
    K = float(m.Gt("small", lt.phi_R) * (lt.xi_A - lt.xi_C) - m.H("small", lt.phi_R))
    xi_fg = float(m.tail_xi("small", K, lt.phi_E))
    psi_as = lt.psi_R - float(sol.flux.dF(1.0)) * (xi_fg - lt.xi_F)
    out["Psi_A_small"] = psi_as
    out["Z_A_small"] = float(fr.z_of_psi(psi_as, True))
    return out
