"""Two-dimensional (x, z, t) segregation in a shear flow: breaking-wave formation.

Solves part 4 (1.1) for u = (u(z), 0, 0) (1.11), ::

    ∂φ/∂t + ∂(φ û(z))/∂x − ∂(S_r F(φ))/∂z = ∂/∂z(D_r ∂φ/∂z),

with û = u − u_frame, on x₀ ≤ x ≤ x₁, 0 ≤ z ≤ 1, for any velocity profile of
:mod:`segcore.profiles`.  With D_r = 0 this is (1.12).  Two configurations:

- ``"periodic"`` in x (a frame velocity of zero by default);
- ``"belt"``: the moving-bed flume / wave frame of part 4 fig. 2(b).  The frame moves with
  u_wave (1.13) of the wave between H_down and H_up, so that û > 0 above z_R (material enters
  from the left, inversely graded with its interface at H_up) and û < 0 below (material
  enters from the right with its interface at H_down).  Outflow boundaries are upwind.

The x-advection is a MUSCL upwind flux of the linear flux û φ with the cell-averaged û
(exact: (ψ(z_{j+½}) − ψ(z_{j−½}))/Δz, (4.2) part 2); the z-segregation is the exact Godunov
MUSCL operator; diffusion is implicit in z.  The unsplit SSP Runge–Kutta step is
CFL-adaptive, ν = Δt (max|û|/Δx + S_r max|F′|/Δz) ≤ ½ keeps 0 ≤ φ ≤ 1 (values outside by
less than the update's round-off, 4ε, are put back on the bound, see ``_flush_roundoff``).
The mass balance ∫φ − (initial + net inflow) is tracked to round-off.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from .._typing import FloatArray
from ..flux import Flux, check_unit
from ..profiles import VelocityProfile
from . import kernels as K
from .diffusion import Diffusion
from .godunov import GodunovKernel
from .loop import Evolution, evolve
from .march import check_cells, check_positive
from .muscl import LIMITERS, SegregationOperator
from .schemes import DEFAULT_SCHEME, check_cfl, parse_scheme
from .timestep import kahan_add, ssp_increment

__all__ = ["wave_speed", "monotone_interface", "solve_2d"]

_B = {"euler": (1.0,), "ssprk2": (0.5, 0.5), "ssprk3": (1 / 6, 1 / 6, 2 / 3)}


def wave_speed(profile: VelocityProfile, Hup: float, Hdown: float) -> float:
    """u_wave = (ψ(H_up) − ψ(H_down))/(H_up − H_down), the mean speed (1.13), part 4."""
    Hup = check_unit("Hup", Hup)
    Hdown = check_unit("Hdown", Hdown)
    if not Hdown < Hup:
        raise ValueError(f"Hdown must be < Hup, got Hdown={Hdown!r}, Hup={Hup!r}")
    p = profile.psi(np.array([Hdown, Hup]))
    return float((p[1] - p[0]) / (Hup - Hdown))


def monotone_interface(
    nx: int, nz: int, x0: float, x1: float, Hup: float, Hdown: float, width: float | None = None
) -> FloatArray:
    """Cell averages of a monotone decreasing interface (part 4 fig. 9a), shape (nz, nx).

    Small particles (φ = 1) lie below z_i(x), which falls linearly from H_up to H_down over
    the middle ``width`` of [x₀, x₁] (default half of it) and is flat outside.
    """
    xc = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
    w = 0.5 * (x1 - x0) if width is None else check_positive("width", width)
    mid = 0.5 * (x0 + x1)
    s = np.clip((xc - (mid - 0.5 * w)) / w, 0.0, 1.0)
    zi = Hup + (Hdown - Hup) * s
    edges = np.linspace(0.0, 1.0, nz + 1)
    frac = (np.minimum(edges[1:, None], zi[None, :]) - edges[:-1, None]) * nz
    return np.clip(frac, 0.0, 1.0)


class _XAdvection:
    """Conservative MUSCL upwind flux of û(z) φ in x (axis 1), with ghost columns."""

    def __init__(self, ubar, dx, limiter, bc, left, right):
        self.u = ubar[:, None]
        self.pos = self.u > 0.0
        self.dx = dx
        self.limiter = limiter
        self.bc = bc
        self.left = left[:, None] if left is not None else None
        self.right = right[:, None] if right is not None else None
        self.boundary_flux = 0.0  # net flux into the domain through x₀ and x₁ (per unit Δz)

    def __call__(self, phi: FloatArray) -> FloatArray:
        nz, nx = phi.shape
        ext = np.empty((nz, nx + 4))
        ext[:, 2:-2] = phi
        if self.bc == "periodic":
            ext[:, :2] = phi[:, -2:]
            ext[:, -2:] = phi[:, :2]
        else:  # inflow state where û points inwards, zero gradient where it points out
            ext[:, :2] = np.where(self.pos, self.left, phi[:, :1])
            ext[:, -2:] = np.where(self.pos, phi[:, -1:], self.right)
        d = ext[:, 1:] - ext[:, :-1]
        s = 0.5 * LIMITERS[self.limiter](d[:, :-1], d[:, 1:])  # slopes of ext[:, 1:-1]
        core = ext[:, 1:-1]
        left_state = core[:, :-1] + s[:, :-1]  # below-face (upwind for û > 0) value
        right_state = core[:, 1:] - s[:, 1:]
        flux = self.u * np.where(self.pos, left_state, right_state)  # nx + 1 faces
        if self.bc != "periodic":
            self.boundary_flux = float(np.sum(flux[:, 0] - flux[:, -1]))
        return (flux[:, :-1] - flux[:, 1:]) / self.dx


#: |φ| (or |φ − 1|) below which a value outside [0, 1] is round-off of the update: the
#: stage values are O(1), so one SSP step carries an absolute error of a few ε
_ROUNDOFF = 4.0 * np.finfo(float).eps


def _flush_roundoff(phi: FloatArray, comp: FloatArray) -> float:
    """Put values outside [0, 1] by less than the update's round-off back on the bound.

    In exact arithmetic the SSP/MUSCL step with ν ≤ ½ keeps 0 ≤ φ ≤ 1.  In floating point a
    cell at φ = 0 next to cells at φ ~ 1e-100 can receive −1e-113: the reconstruction
    c + s with s ≈ −c rounds below zero and the upwind flux out of the empty cell is then
    negative.  Such values are far below the absolute round-off ε·max φ = ε of an O(1)
    update, so they are set to the bound (and their Kahan compensation cleared).  Larger
    violations are left untouched so that a real loss of monotonicity stays visible.
    Returns the mass change Σ(new − old) (per unit cell area), which enters ``mass_drift``.
    """
    low = (phi < 0.0) & (phi >= -_ROUNDOFF)
    high = (phi > 1.0) & (phi <= 1.0 + _ROUNDOFF)
    if not (low.any() or high.any()):
        return 0.0
    change = float(-np.sum(phi[low]) + np.sum(1.0 - phi[high]))
    phi[low] = 0.0
    phi[high] = 1.0
    comp[low | high] = 0.0
    return change


def _check_scheme(scheme: str, cfl: float | None):
    """The 2D scheme (MUSCL–Hancock is 1D only) and its CFL number."""
    sch = parse_scheme(scheme)
    if sch.rk == "hancock":
        raise ValueError(
            f"scheme {scheme!r} is 1D only; use godunov or muscl-<limiter>[-rk3] in 2D"
        )
    return sch, check_cfl(cfl, sch)


def _columns(profile: VelocityProfile, nz: int, u_frame: float, bc: str, Hup: float,
             Hdown: float) -> tuple:  # fmt: skip
    """Cell averages of û (exact, (4.2) part 2), the centres, and the belt inflow columns."""
    zf = np.linspace(0.0, 1.0, nz + 1)
    ubar = np.diff(profile.psi(zf)) / (1.0 / nz) - u_frame
    left = right = None
    if bc == "belt":  # exact cell averages of the inflow columns
        left = np.clip((np.minimum(zf[1:], Hup) - zf[:-1]) * nz, 0.0, 1.0)
        right = np.clip((np.minimum(zf[1:], Hdown) - zf[:-1]) * nz, 0.0, 1.0)
    return ubar, 0.5 * (zf[1:] + zf[:-1]), left, right


def _numpy_advance_2d(phi: FloatArray, grid: tuple, flux: Flux, Sr: float, sch, nu: float,
                      bc: str, acc: FloatArray):  # fmt: skip
    """The numpy path of :func:`solve_2d`: one Python-level SSP step per iteration."""
    ubar, left, right, dx, dz, Dr = grid
    nz = phi.shape[0]
    seg = SegregationOperator(GodunovKernel(flux, Sr), nz, dz, sch.limiter)
    adv = _XAdvection(ubar, dx, sch.limiter, bc, left, right)
    diff = Diffusion(Dr, nz, dz) if Dr > 0.0 else None
    umax = float(np.max(np.abs(ubar)))
    stage_flux: list[float] = []
    comp = np.zeros_like(phi)

    def increment(v: FloatArray, dt: float) -> FloatArray:
        rhs = adv(v) + seg(v)
        stage_flux.append(adv.boundary_flux * dt * dz)
        if diff is None:
            return dt * rhs
        return diff.solve(dt * (rhs + diff.apply(v)), dt)

    def advance(t: float, target: float, max_steps: int) -> tuple[float, int]:
        steps = 0
        with np.errstate(under="ignore"):
            while t < target * (1.0 - 1e-15) and steps < max_steps:
                rate = umax / dx + seg.max_speed(phi) / dz
                dt = target - t if rate == 0.0 else min(nu / rate, target - t)
                stage_flux.clear()
                kahan_add(phi, comp, ssp_increment(partial(increment, dt=dt), phi, sch.rk))
                acc[1] += _flush_roundoff(phi, comp) * dx * dz
                acc[0] += sum(b * f for b, f in zip(_B[sch.rk], stage_flux, strict=True))
                t += dt
                steps += 1
        return t, steps

    return advance


def _numba_advance_2d(phi: FloatArray, grid: tuple, p: FloatArray, sch, nu: float,
                      acc: FloatArray):  # fmt: skip
    """The compiled path of :func:`solve_2d`: chunks of steps in :func:`kernels.plane_advance`."""
    ubar, left, right, dx, dz, Dr = grid
    nz, nx = phi.shape
    belt = left is not None
    zeros = np.zeros(nz)
    geo = (np.ascontiguousarray(ubar, dtype=float), zeros if left is None else left,
           zeros if right is None else right, belt, K.LIMITER_CODES[sch.limiter], dx, dz)  # fmt: skip
    comp = np.zeros_like(phi)
    work = np.zeros((5, nz, nx))
    rows = np.zeros((6, max(nx + 4, nz)))
    umax = float(np.max(np.abs(ubar)))
    rk = K.RK_CODES[sch.rk]
    kacc = np.zeros(2)

    def advance(t: float, target: float, max_steps: int) -> tuple[float, int]:
        kacc[:] = 0.0
        out = K.plane_advance(phi, comp, work, rows, kacc, t, target, max_steps, nu, rk, geo, p,
                              umax, Dr, _ROUNDOFF)  # fmt: skip
        acc[0] += kacc[0]
        acc[1] += kacc[1] * dx * dz
        return out

    advance(0.0, 0.0, 0)  # compile (or load from the cache) outside the timed loop
    return advance


def _initial_state(phi0: FloatArray | None, nx: int, nz: int, x0: float, x1: float, Hup: float,
                   Hdown: float) -> FloatArray:  # fmt: skip
    """A copy of ``phi0`` (checked: shape (nz, nx), values in [0, 1]), or the monotone interface."""
    if phi0 is None:
        return monotone_interface(nx, nz, x0, x1, Hup, Hdown)
    phi = np.array(phi0, dtype=float, copy=True)
    if phi.shape != (nz, nx) or not (np.min(phi) >= 0.0 and np.max(phi) <= 1.0):
        raise ValueError(f"phi0 must have shape (nz, nx) = ({nz}, {nx}) with values in [0, 1]")
    return phi


def solve_2d(
    flux: Flux,
    profile: VelocityProfile,
    Sr: float,
    t_end: float,
    nx: int = 200,
    nz: int = 100,
    *,
    Dr: float = 0.0,
    x0: float = -1.0,
    x1: float = 1.0,
    bc: str = "belt",
    Hup: float = 0.9,
    Hdown: float = 0.1,
    u_frame: float | None = None,
    phi0: FloatArray | None = None,
    scheme: str = DEFAULT_SCHEME,
    cfl: float | None = None,
    snapshots: int = 0,
    max_steps: int | None = None,
    progress=None,
    on_snapshot=None,
) -> Evolution:
    """Evolve φ(x, z, t) from a monotone interface (or ``phi0``) to ``t_end``.

    Parameters
    ----------
    flux, profile :
        The segregation flux F and the velocity profile u(z).
    Sr, Dr : float
        S_r > 0 and D_r ≥ 0 of (1.1), part 4.
    t_end : float
        Final time.
    nx, nz : int
        Cells in x and z.
    x0, x1 : float
        The x interval.
    bc : {"belt", "periodic"}
        Boundary conditions in x (see the module docstring).
    Hup, Hdown : float
        Interface heights upstream and downstream (belt inflow states, initial interface).
    u_frame : float, optional
        Frame velocity; default u_wave (1.13) for ``"belt"``, 0 for ``"periodic"``.
    phi0 : array (nz, nx), optional
        Initial state; default :func:`monotone_interface`.
    snapshots : int
        Store this many evenly spaced states in ``history``.
    progress : callable, optional
        ``progress(fraction)`` about every 0.05 s; returning ``False`` cancels the run.
    on_snapshot : callable, optional
        ``on_snapshot(t, phi)`` as each snapshot is stored (live animation).

    Returns
    -------
    Evolution
        ``phi`` of shape (nz, nx); ``history`` holds ``x``, ``z`` (centres), ``u``,
        ``u_frame``, ``inflow`` (net mass inflow) and the snapshots.
    """
    sch, nu = _check_scheme(scheme, cfl)
    Sr = check_positive("Sr", Sr)
    Dr = check_positive("Dr", Dr, allow_zero=True)
    t_end = check_positive("t", t_end, allow_zero=True)
    nx, nz = check_cells(nx, "nx", 4), check_cells(nz, "nz")
    if bc not in ("belt", "periodic") or not x1 > x0:
        raise ValueError(f"bc must be 'belt' or 'periodic' and x1 > x0, got bc={bc!r}, "
                         f"x0={x0!r}, x1={x1!r}")  # fmt: skip
    if u_frame is None:
        u_frame = wave_speed(profile, Hup, Hdown) if bc == "belt" else 0.0
    dx, dz = (x1 - x0) / nx, 1.0 / nz
    ubar, zc, left, right = _columns(profile, nz, u_frame, bc, Hup, Hdown)
    phi = _initial_state(phi0, nx, nz, x0, x1, Hup, Hdown)
    cell = dx * dz
    mass0 = float(np.sum(phi) * cell)
    acc = np.zeros(2)  # net inflow, flushed round-off (mass units)
    grid = (ubar, left, right, dx, dz, Dr)
    name = K.backend(flux)
    params = K.cubic_params(flux, Sr)  # not None whenever the backend is numba
    if name == "numba" and params is not None:
        advance = _numba_advance_2d(phi, grid, params, sch, nu, acc)
    else:
        advance = _numpy_advance_2d(phi, grid, flux, Sr, sch, nu, bc, acc)
    run = evolve(advance, phi, t_end, snapshots=snapshots, progress=progress,
                 max_steps=max_steps, on_snapshot=on_snapshot)  # fmt: skip
    inflow = float(acc[0])
    # "flushed": the mass removed by _flush_roundoff (part of mass_drift)
    hist = {"x": x0 + (np.arange(nx) + 0.5) * dx, "z": zc, "u": ubar + u_frame,
            "u_frame": u_frame, "inflow": inflow, "cancelled": run["cancelled"],
            "flushed": float(acc[1])}  # fmt: skip
    if snapshots > 0:
        hist["t"], hist["phi"] = run["hist_t"], run["hist_phi"]
    mass = float(np.sum(phi) * cell)
    # Evolution.mass_drift compares mass with mass0: fold the net inflow into mass0
    return Evolution(phi, run["steps"], run["t"], run["runtime_s"], mass0 + inflow, mass,
                     sch.name, hist, name)  # fmt: skip
