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
import time

import numpy as np
from numpy.typing import NDArray

from ..flux import Flux, check_unit
from .diffusion import Diffusion
from .godunov import GodunovKernel
from .march import MarchResult, check_cells, check_positive
from .muscl import SegregationOperator
from .schemes import DEFAULT_SCHEME, check_cfl, parse_scheme
from .timestep import kahan_add, ssp_increment

__all__ = ["box_height", "shearbox_initial", "solve_shearbox"]

FloatArray = NDArray[np.float64]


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
) -> MarchResult:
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
        ``progress(fraction)``; returning ``False`` cancels the run (``history['cancelled']``).

    Returns
    -------
    MarchResult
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
        if phi.shape != (n,) or not (phi.min() >= 0.0 and phi.max() <= 1.0):
            raise ValueError(f"phi0 must hold n={n} values in [0, 1]")
    dz = H / n
    # the pure-phase ghosts (1 below, 0 above) enter only the limited slopes of the wall cells
    op = SegregationOperator(GodunovKernel(flux, Sr), n, dz, sch.limiter)
    diff = Diffusion(Dr, n, dz) if Dr > 0.0 else None

    def increment(v: FloatArray, dt: float) -> FloatArray:
        if diff is None:
            return dt * op(v)
        return diff.solve(dt * (op(v) + diff.apply(v)), dt)

    def hancock(v: FloatArray, dt: float) -> FloatArray:  # one-step MUSCL–Hancock + BE diffusion
        d = op.hancock_increment(v, dt)
        return d if diff is None else diff.solve(d + dt * diff.apply(v), dt)

    out_t = list(np.linspace(0.0, t_end, snapshots + 1)[1:]) if snapshots > 0 else []
    hist_t, hist_phi = [0.0], [phi.copy()]
    comp = np.zeros_like(phi)
    mass0 = float(np.sum(phi) * dz)
    t, steps, cancelled = 0.0, 0, False
    smax, saturated = op.kernel.max_speed, False
    t0 = time.perf_counter()
    with np.errstate(under="ignore"):
        while t < t_end * (1.0 - 1e-15):
            # the local bound can never exceed the global one: once it is reached, stop
            # evaluating it (the pure phases at the walls make this happen within steps)
            s = smax if saturated else op.max_speed(phi)
            saturated = saturated or s >= smax
            target = out_t[0] if out_t else t_end
            dt = target - t if s == 0.0 else min(nu * dz / s, target - t)
            if sch.rk == "hancock":
                kahan_add(phi, comp, hancock(phi, dt))
            else:
                kahan_add(phi, comp, ssp_increment(lambda v, h=dt: increment(v, h), phi, sch.rk))
            t += dt
            steps += 1
            if out_t and t >= out_t[0] * (1.0 - 1e-15):
                out_t.pop(0)
                hist_t.append(t)
                hist_phi.append(phi.copy())
            if max_steps is not None and steps > max_steps:
                raise ValueError(f"max_steps={max_steps} exceeded at t={t:g}")
            if progress is not None and steps % 200 == 0 and progress(t / t_end) is False:
                cancelled = True
                break
    runtime = time.perf_counter() - t0
    hist = {"z": (np.arange(n) + 0.5) * dz, "H": H, "cancelled": cancelled}
    if snapshots > 0:
        hist["t"] = np.array(hist_t)
        hist["phi"] = np.array(hist_phi)
    return MarchResult(phi, steps, t, runtime, mass0, float(np.sum(phi) * dz), sch.name, hist)
