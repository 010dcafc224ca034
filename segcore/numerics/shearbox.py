"""Time-dependent shear-box solve: segregation with diffusive remixing (van der Vaart et al. 2015).

Solves part 3 (3.2), ∂φ/∂t̂ − ∂(S_r F(φ))/∂ẑ = ∂/∂ẑ(D_r ∂φ/∂ẑ), with the no-flux condition
(3.3) at the base and the surface, on 0 ≤ ẑ ≤ H.  Heights are in units of the displacement
amplitude A = h tan θ_max, so the box is H = 1/tan θ_max high (θ_max = 30° in the paper, which
gives H = √3), and ∫ φ dẑ = Φ H is conserved ((3.16), part 3).

The segregation term is the MUSCL/Godunov operator; diffusion is implicit (no parabolic
step limit) as a backward-Euler stage inside each SSP Runge–Kutta stage (IMEX), so bounds
are preserved and the discrete steady state — the balance (3.12) at every face — is a fixed
point of the step.  The step is CFL-adaptive in the segregation speed only.
"""

from __future__ import annotations

import math

import numpy as np

from .._typing import FloatArray
from ..flux import Flux, check_unit
from .column import solve_column
from .loop import Evolution
from .march import check_cells, check_positive
from .schemes import DEFAULT_SCHEME, check_cfl, parse_scheme

__all__ = ["box_height", "shearbox_initial", "solve_shearbox"]


def box_height(theta_max_deg: float = 30.0) -> float:
    """H = h/A = 1/tan θ_max: the box height in units of the amplitude A = h tan θ_max."""
    th = check_positive("theta_max", theta_max_deg)
    if th >= 90.0:
        raise ValueError(f"theta_max must lie in (0, 90) degrees, got {theta_max_deg!r}")
    return 1.0 / math.tan(math.radians(th))


def shearbox_initial(Phi: float, n: int, kind: str = "graded") -> FloatArray:
    """Initial cell averages with small-particle fraction Φ.

    ``"graded"``: large particles at the bottom, small on top (the experiment of part 3),
    φ = 0 below (1 − Φ)H and 1 above; ``"mixed"``: φ = Φ everywhere.
    """
    Phi = check_unit("Phi", Phi)
    n = check_cells(n)
    if kind == "mixed":
        return np.full(n, Phi)
    if kind == "graded":
        edges = np.linspace(0.0, 1.0, n + 1)
        return np.clip((edges[1:] - np.maximum(edges[:-1], 1.0 - Phi)) * n, 0.0, 1.0)
    raise ValueError(f"kind must be 'graded' or 'mixed', got {kind!r}")


def solve_shearbox(
    flux: Flux,
    Sr: float,
    Dr: float,
    Phi: float,
    t_end: float,
    n: int = 200,
    *,
    H: float | None = None,
    phi0: FloatArray | None = None,
    initial: str = "graded",
    scheme: str = DEFAULT_SCHEME,
    cfl: float | None = None,
    snapshots: int = 0,
    max_steps: int | None = None,
    progress=None,
    on_snapshot=None,
) -> Evolution:
    """Evolve the shear box from t̂ = 0 to ``t_end``.

    Parameters
    ----------
    flux : Flux
        The segregation flux F (cubic κ in part 3).
    Sr, Dr : float
        Segregation S_r > 0 and remixing D_r ≥ 0 numbers of (3.2).
    Phi : float
        Small-particle fraction Φ ∈ [0, 1] (used for the initial state unless ``phi0``).
    t_end : float
        Final time t̂ ≥ 0 (in oscillation periods).
    n : int
        Number of cells.
    H : float, optional
        Box height in units of A; default 1/tan 30° = √3.
    phi0 : array, optional
        Initial cell averages (overrides ``Phi`` and ``initial``).
    initial : {"graded", "mixed"}
        See :func:`shearbox_initial`.
    scheme, cfl :
        As for :func:`segcore.numerics.march.march_xi`.
    snapshots : int
        Store this many evenly spaced states (plus t = 0) in ``history`` (``t``, ``phi``).
    progress : callable, optional
        ``progress(fraction)`` about every 0.05 s; returning ``False`` cancels the run
        (``history['cancelled']``).
    on_snapshot : callable, optional
        ``on_snapshot(t, phi)`` as each snapshot is stored.

    Returns
    -------
    Evolution
        ``phi`` on cell centres ``history['z']``.
    """
    sch = parse_scheme(scheme)
    nu = check_cfl(cfl, sch)
    Sr = check_positive("Sr", Sr)
    Dr = check_positive("Dr", Dr, allow_zero=True)
    t_end = check_positive("t", t_end, allow_zero=True)
    H = box_height() if H is None else check_positive("H", H)
    n = check_cells(n)
    if phi0 is None:
        phi = shearbox_initial(Phi, n, initial)
    else:
        phi = np.array(phi0, dtype=float, copy=True)
        if phi.shape != (n,) or not (np.min(phi) >= 0.0 and np.max(phi) <= 1.0):
            raise ValueError(f"phi0 must hold n={n} values in [0, 1]")
    return solve_column(flux, Sr, Dr, phi, t_end, H / n, sch, nu, snapshots=snapshots,
                        max_steps=max_steps, progress=progress, on_snapshot=on_snapshot,
                        extra={"z": (np.arange(n) + 0.5) * H / n, "H": H})  # fmt: skip
