"""The steady breaking size-segregation wave with diffusive remixing (Gajjar et al. 2016, part 4).

With a remixing coefficient D_r > 0, part 4 (1.1) in the frame of the wave, ::

    ∂φ/∂t + ∂(φ û(z))/∂x − ∂(S_r F(φ))/∂z = ∂/∂z(D_r ∂φ/∂z),   û = u(z) − u_frame,

has no closed-form steady state.  :func:`diffusive_wave` finds it by relaxation: the belt
solve of :func:`segcore.numerics.solver2d.solve_2d` started from the cell averages of the
exact D_r = 0 wave of part 4 §2 (:func:`exact_wave_cells`, or a warm start), marched in
chunks until the residual max|φ(t + Δt) − φ(t)|/Δt falls below a tolerance (or a bounded
time is reached).

What "steady" means in the belt frame.  The frame speed u_wave (1.13) balances the small-
particle fluxes of the two sharp inflow states, (ψ(H_up) − ψ(H_down)) − u_wave (H_up −
H_down) = 0.  With D_r > 0 the lower (leftward) layer carries a diffusive tail of large
grains out through the upstream boundary x₀, so the net inflow q of small particles is not
zero and the wave drifts at c = q/(H_up − H_down) (a shift s of the wave changes the mass
by s (H_up − H_down)).  After each chunk the frame speed is corrected by that drift,
u_frame ← u_frame + q/(H_up − H_down) (the inflow changes by −c (H_up − H_down), which
cancels q to first order), so the march converges to a state that is steady in a frame
moving at u_frame; u_frame − u_wave is O(D_r) and shrinks as the domain grows (the tail
that leaks out decays upstream).  The position of the wave along x is neutral; it is fixed
by the mass of the initial state (the exact wave's), as the corrected frame keeps the net
inflow at zero.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .._typing import FloatArray
from ..budget import check_work, estimate_wave2d
from .march import check_cells, check_positive
from .schemes import DEFAULT_SCHEME
from .solver2d import solve_2d

__all__ = ["DiffusiveWave", "exact_wave_cells", "wave_time_scale", "diffusive_wave",
           "estimate_diffusive_wave"]  # fmt: skip


#: Default chunks of the march (the residual is measured over each one) …
CHUNKS = 40
#: … and the default tolerance of the residual max|Δφ|/Δt (per unit time of (1.1)).
TOL = 1e-3


@dataclass(frozen=True)
class DiffusiveWave:
    """The relaxed diffusive wave on an ``nx`` × ``nz`` grid of [x₀, x₁] × [0, 1].

    Attributes
    ----------
    phi : ndarray (nz, nx)
        Cell averages of φ.
    x, z : ndarray
        Cell centres.
    x0, x1, Dr : float
        The domain and the remixing coefficient.
    t : float
        Time marched.
    steps : int
        Time steps taken.
    residual : float
        max|φ(t) − φ(t − Δt)|/Δt over the last chunk Δt.
    converged : bool
        ``residual ≤ tol`` was reached before ``t_max``.
    u_frame, u_wave : float
        The frame speed of the steady state and u_wave (1.13) of the D_r = 0 wave.
    mass_drift : float
        (final mass − initial mass − net inflow)/initial mass: round-off.
    runtime_s : float
        Wall-clock time of the march.
    backend : str
        ``"numba"`` or ``"numpy"``.
    """

    phi: FloatArray
    x: FloatArray
    z: FloatArray
    x0: float
    x1: float
    Dr: float
    t: float
    steps: int
    residual: float
    converged: bool
    u_frame: float
    u_wave: float
    mass_drift: float
    runtime_s: float
    backend: str


def exact_wave_cells(sol, nx: int, nz: int, x0: float, x1: float, sub: int = 4) -> FloatArray:
    """Cell averages (nz, nx) of the exact wave φ(x, z) of ``sol`` (``sub`` × ``sub`` midpoints).

    A discontinuity through a cell costs at most ~1/(2 sub) of its jump there.
    """
    nx, nz = check_cells(nx, "nx", 4), check_cells(nz, "nz")
    dx, dz = (x1 - x0) / nx, 1.0 / nz
    g = (np.arange(sub) + 0.5) / sub
    xs = x0 + dx * (np.arange(nx)[:, None] + g[None, :]).ravel()
    zs = dz * (np.arange(nz)[:, None] + g[None, :]).ravel()
    f = sol.phi_xz(xs[None, :], zs[:, None])
    return f.reshape(nz, sub, nx, sub).mean(axis=(1, 3))


def _umax(sol) -> float:
    """max |u − u_wave| over the depth (u is monotone: the samples include z = 0, 1)."""
    fr = sol.frame
    return float(np.max(np.abs(fr.profile.u(np.linspace(0.0, 1.0, 2001)) - fr.u_wave)))


def wave_time_scale(sol, x0: float, x1: float) -> float:
    """The chunk Δt of the relaxation: 0.4 (x₁ − x₀)/max|û|, a fraction of a transit time."""
    return 0.4 * (x1 - x0) / _umax(sol)


def _domain(sol, x0: float | None, x1: float | None) -> tuple[float, float]:
    """The solver's domain: the wave's extent with a margin of 0.6 of its length by default."""
    xa, xb = sol.x_range(margin=0.6)
    x0 = xa if x0 is None else float(x0)
    x1 = xb if x1 is None else float(x1)
    if not (np.isfinite(x0) and np.isfinite(x1) and x1 > x0):
        raise ValueError(f"x0 and x1 must be finite with x1 > x0, got x0={x0!r}, x1={x1!r}")
    return x0, x1


def estimate_diffusive_wave(sol, nx: int, nz: int, t_max: float, x0: float | None = None,
                            x1: float | None = None, scheme: str = DEFAULT_SCHEME) -> float:  # fmt: skip
    """Work units (:mod:`segcore.budget`) of :func:`diffusive_wave` marched to ``t_max``."""
    x0, x1 = _domain(sol, x0, x1)
    fr = sol.frame
    return estimate_wave2d(nx, nz, t_max, fr.Sr, sol.flux, _umax(sol), x1 - x0, scheme)


def diffusive_wave(
    sol,
    Dr: float,
    nx: int = 64,
    nz: int = 32,
    *,
    x0: float | None = None,
    x1: float | None = None,
    phi0: FloatArray | None = None,
    u_frame: float | None = None,
    tol: float = TOL,
    t_max: float | None = None,
    chunk: float | None = None,
    scheme: str = DEFAULT_SCHEME,
    max_work: float | None = None,
) -> DiffusiveWave:
    """Relax part 4 (1.1) with remixing D_r to its steady state, from the exact D_r = 0 wave.

    Parameters
    ----------
    sol : BreakingWaveSolution
        The exact wave (:func:`segcore.waves.breaking.breaking_wave`): its flux, profile,
        H_up, H_down and S_r set the problem.
    Dr : float
        D_r ≥ 0 (at 0 the march relaxes the exact wave's cell averages to the scheme's own
        steady state).
    nx, nz : int
        Cells in x and z.
    x0, x1 : float, optional
        The domain; default the wave's extent with a margin of 0.6 of its length.
    phi0 : ndarray (nz, nx), optional
        Initial state (a warm start); default :func:`exact_wave_cells`.
    u_frame : float, optional
        Initial frame speed (a warm start's); default u_wave (1.13).
    tol : float
        Stop when max|Δφ|/Δt over a chunk is at most ``tol``.
    t_max : float, optional
        Longest time marched; default :data:`CHUNKS` chunks.
    chunk : float, optional
        Δt between two residual checks; default :func:`wave_time_scale`.
    scheme : str
        A 2D scheme of :func:`solve_2d`.
    max_work : float, optional
        Limit of the work estimate to ``t_max`` (:func:`segcore.budget.check_work`).

    Returns
    -------
    DiffusiveWave
    """
    Dr = check_positive("Dr", Dr, allow_zero=True)
    tol = check_positive("tol", tol)
    x0, x1 = _domain(sol, x0, x1)
    dt = wave_time_scale(sol, x0, x1) if chunk is None else check_positive("chunk", chunk)
    t_max = CHUNKS * dt if t_max is None else check_positive("t_max", t_max, allow_zero=True)
    check_work(estimate_diffusive_wave(sol, nx, nz, t_max, x0, x1, scheme), "nx, nz and t_max",
               max_work)  # fmt: skip
    fr = sol.frame
    phi = exact_wave_cells(sol, nx, nz, x0, x1) if phi0 is None else phi0
    uf = fr.u_wave if u_frame is None else float(u_frame)
    cell = (x1 - x0) / nx / nz
    mass0 = float(np.sum(phi) * cell)
    inflow, t, steps, res, backend = 0.0, 0.0, 0, np.inf, "numpy"
    start = time.perf_counter()
    while t < t_max * (1.0 - 1e-12) and not res <= tol:
        step = min(dt, t_max - t)
        r = solve_2d(sol.flux, fr.profile, fr.Sr, step, nx, nz, Dr=Dr, x0=x0, x1=x1, bc="belt",
                     Hup=fr.Hup, Hdown=fr.Hdown, u_frame=uf, phi0=phi, scheme=scheme)  # fmt: skip
        res = float(np.max(np.abs(r.phi - phi))) / step
        q = float(r.history["inflow"])
        inflow += q
        uf += q / step / fr.dH  # cancel the drift c = q/(H_up − H_down) (module docstring)
        phi, t, steps, backend = r.phi, t + step, steps + r.steps, r.backend
    mass = float(np.sum(phi) * cell)
    return DiffusiveWave(
        phi=phi, x=x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx, z=(np.arange(nz) + 0.5) / nz,
        x0=x0, x1=x1, Dr=Dr, t=t, steps=steps, residual=res, converged=bool(res <= tol),
        u_frame=uf, u_wave=fr.u_wave, mass_drift=(mass - mass0 - inflow) / mass0,
        runtime_s=time.perf_counter() - start, backend=backend,
    )  # fmt: skip
