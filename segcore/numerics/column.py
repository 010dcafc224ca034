"""One vertical column: φ_t + (−S_r F(φ))_z = (D_r φ_z)_z between two no-flux walls.

This is the equation of the ξ-march of the inflow problems (part 2, (4.3), with remixing as
in part 3, (3.2)) and of the shear box (part 3, (3.2)–(3.3)): N equal cells, zero total flux
through the base and the surface, the MUSCL/Godunov segregation operator and implicit
diffusion (an IMEX backward-Euler stage inside each SSP Runge–Kutta stage, so bounds are
kept and every discrete steady state is a fixed point).  The steps are CFL-adaptive in the
segregation speed and are taken by the compiled kernels of :mod:`segcore.numerics.kernels`
or by the numpy operators, inside the shared loop :func:`segcore.numerics.loop.evolve`.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from .._typing import FloatArray
from ..flux import Flux
from . import kernels as K
from .diffusion import Diffusion
from .godunov import GodunovKernel
from .loop import Advance, Evolution, evolve
from .muscl import SegregationOperator
from .schemes import Scheme
from .timestep import kahan_add, ssp_increment

__all__ = ["solve_column"]


def _numpy_advance(flux: Flux, Sr: float, Dr: float, phi: FloatArray, dz: float, sch: Scheme,
                   nu: float) -> Advance:  # fmt: skip
    """The numpy path: one Python-level SSP step per iteration."""
    n = phi.size
    op = SegregationOperator(GodunovKernel(flux, Sr), n, dz, sch.limiter)
    diff = Diffusion(Dr, n, dz) if Dr > 0.0 else None
    comp = np.zeros_like(phi)
    smax, sat = op.kernel.max_speed, [False]

    def increment(v: FloatArray, dt: float) -> FloatArray:
        if diff is None:
            return dt * op(v)
        return diff.solve(dt * (op(v) + diff.apply(v)), dt)

    def hancock(v: FloatArray, dt: float) -> FloatArray:  # one-step MUSCL–Hancock + BE diffusion
        d = op.hancock_increment(v, dt)
        return d if diff is None else diff.solve(d + dt * diff.apply(v), dt)

    def advance(t: float, target: float, max_steps: int) -> tuple[float, int]:
        steps = 0
        with np.errstate(under="ignore"):  # gradual underflow of tiny slopes is harmless
            while t < target * (1.0 - 1e-15) and steps < max_steps:
                # the local bound never exceeds the global one: once reached, stop evaluating
                s = smax if sat[0] else op.max_speed(phi)
                sat[0] = sat[0] or s >= smax
                dt = target - t if s == 0.0 else min(nu * dz / s, target - t)
                if sch.rk == "hancock":
                    kahan_add(phi, comp, hancock(phi, dt))
                else:
                    kahan_add(phi, comp, ssp_increment(partial(increment, dt=dt), phi, sch.rk))
                t += dt
                steps += 1
        return t, steps

    return advance


def _numba_advance(p: FloatArray, Dr: float, phi: FloatArray, dz: float, sch: Scheme,
                   nu: float) -> Advance:  # fmt: skip
    """The compiled path: chunks of steps inside :func:`kernels.column_advance`."""
    n = phi.size
    comp = np.zeros(n)
    work = np.zeros((8, n))
    state = np.zeros(1)
    lim, rk = K.LIMITER_CODES[sch.limiter], K.RK_CODES[sch.rk]

    def advance(t: float, target: float, max_steps: int) -> tuple[float, int]:
        return K.column_advance(phi, comp, work, state, t, target, max_steps, nu, dz, lim, rk,
                                p, Dr)  # fmt: skip

    advance(0.0, 0.0, 0)  # compile (or load from the cache) outside the timed loop
    return advance


def solve_column(
    flux: Flux,
    Sr: float,
    Dr: float,
    phi0: FloatArray,
    t_end: float,
    dz: float,
    sch: Scheme,
    nu: float,
    *,
    snapshots: int = 0,
    max_steps: int | None = None,
    progress=None,
    on_snapshot=None,
    extra: dict | None = None,
) -> Evolution:
    """Evolve the (validated) column ``phi0`` of cells of size ``dz`` from 0 to ``t_end``.

    Returns an :class:`Evolution` whose ``history`` has ``cancelled``, the items of
    ``extra`` and, with ``snapshots``, ``t`` and ``phi``.
    """
    phi = np.array(phi0, dtype=float, copy=True)
    mass0 = float(np.sum(phi) * dz)
    name = K.backend(flux)
    params = K.cubic_params(flux, Sr)  # not None whenever the backend is numba
    if name == "numba" and params is not None:
        advance = _numba_advance(params, Dr, phi, dz, sch, nu)
    else:
        advance = _numpy_advance(flux, Sr, Dr, phi, dz, sch, nu)
    run = evolve(advance, phi, t_end, snapshots=snapshots, progress=progress,
                 max_steps=max_steps, on_snapshot=on_snapshot)  # fmt: skip
    hist: dict = {**(extra or {}), "cancelled": run["cancelled"]}
    if snapshots > 0:
        hist["t"], hist["phi"] = run["hist_t"], run["hist_phi"]
    return Evolution(phi, run["steps"], run["t"], run["runtime_s"], mass0,
                     float(np.sum(phi) * dz), sch.name, hist, name)  # fmt: skip
