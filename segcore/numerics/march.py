"""High-order march in ξ for the steady inflow problems of Gajjar & Gray (2014), part 2.

Solves φ_ξ + (−S_r F(φ))_ψ = 0 (part 2, (4.3)) on ψ ∈ [0, 1] from the inflow ξ = 0, with
no flux through the base and the free surface ((2.21), part 2).  ξ plays the part of time.
The discretisation is the conservative MUSCL/Godunov operator of
:mod:`segcore.numerics.muscl` with an SSP Runge–Kutta step whose size is chosen every step
from the local wave-speed bound (CFL-adaptive), and the last step lands on ``xi_end``.

The inflow cell averages for the two problems of part 2 are :func:`inflow_cells`: a
homogeneous mixture φ₀ (§5) or a normally graded one, large below ψ_A and small above (§6).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..flux import Flux, check_unit
from .godunov import GodunovKernel
from .muscl import SegregationOperator
from .schemes import DEFAULT_SCHEME, check_cfl, parse_scheme
from .timestep import kahan_add, ssp_increment

__all__ = ["MarchResult", "march_xi", "inflow_cells", "check_cells", "check_positive"]

FloatArray = NDArray[np.float64]


@dataclass
class MarchResult:
    """The outcome of a finite-volume solve.

    Attributes
    ----------
    phi : ndarray
        Cell averages at the end (shape (N,) in 1D, (Nz, Nx) in 2D).
    steps : int
        Number of steps taken.
    t : float
        The final ξ (or t).
    runtime_s : float
        Wall-clock time of the step loop.
    mass0, mass : float
        ∫ φ (cell sum × cell size) at the start and at the end.
    scheme : str
        The scheme name.
    history : dict
        Optional stored snapshots (solver dependent).
    """

    phi: FloatArray
    steps: int
    t: float
    runtime_s: float
    mass0: float
    mass: float
    scheme: str
    history: dict = field(default_factory=dict)

    @property
    def mass_drift(self) -> float:
        """Relative change of the mass (absolute when the initial mass is zero)."""
        return (self.mass - self.mass0) / (abs(self.mass0) if self.mass0 != 0 else 1.0)

    @property
    def min_phi(self) -> float:
        return float(np.min(self.phi))

    @property
    def max_phi(self) -> float:
        return float(np.max(self.phi))


def check_cells(n: int, name: str = "n", lo: int = 2, hi: int = 10**7) -> int:
    """Validate a cell count."""
    try:
        v = int(n)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {n!r}") from None
    if v != n or not (lo <= v <= hi):
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {n!r}")
    return v


def check_positive(name: str, value: float, allow_zero: bool = False) -> float:
    """Validate a positive (or non-negative) finite number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}") from None
    ok = np.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)
    if not ok:
        rel = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be a finite number {rel}, got {value!r}")
    return v


def inflow_cells(problem: str, value: float, n: int) -> FloatArray:
    """Exact cell averages of the inflow concentration at ξ = 0.

    Parameters
    ----------
    problem : {"homogeneous", "graded"}
        Homogeneous inflow φ = φ₀ (part 2 §5) or normally graded inflow with large particles
        below ψ_A and small above (part 2 §6), i.e. φ = 0 for ψ < ψ_A and 1 above.
    value : float
        φ₀ or ψ_A in [0, 1].
    n : int
        Number of cells on ψ ∈ [0, 1].
    """
    n = check_cells(n)
    if problem == "homogeneous":
        return np.full(n, check_unit("phi0", value))
    if problem == "graded":
        psiA = check_unit("psiA", value)
        edges = np.linspace(0.0, 1.0, n + 1)
        # fraction of each cell above ψ_A
        return np.clip((edges[1:] - np.maximum(edges[:-1], psiA)) * n, 0.0, 1.0)
    raise ValueError(f"problem must be 'homogeneous' or 'graded', got {problem!r}")


def march_xi(
    flux: Flux,
    Sr: float,
    phi0: FloatArray,
    xi_end: float,
    scheme: str = DEFAULT_SCHEME,
    cfl: float | None = None,
    max_steps: int | None = None,
    progress=None,
) -> MarchResult:
    """March cell averages ``phi0`` on N equal cells of ψ ∈ [0, 1] from ξ = 0 to ``xi_end``.

    Parameters
    ----------
    flux : Flux
        The segregation flux F.
    Sr : float
        Segregation number S_r > 0.
    phi0 : array_like
        Inflow cell averages (N ≥ 2 values in [0, 1]).
    xi_end : float
        Downstream distance ξ ≥ 0.
    scheme : str
        ``"godunov"`` or ``"muscl-<limiter>[-rk3]"`` (see :mod:`segcore.numerics.schemes`).
    cfl : float, optional
        CFL number in (0, limit]; the scheme's default when omitted.
    max_steps : int, optional
        Safety cap on the number of steps (``ValueError`` when exceeded).
    progress : callable, optional
        ``progress(fraction)`` every 200 steps; returning ``False`` cancels the march
        (``history['cancelled']`` is then True and ``t`` < ``xi_end``).

    Returns
    -------
    MarchResult
    """
    sch = parse_scheme(scheme)
    nu = check_cfl(cfl, sch)
    Sr = check_positive("Sr", Sr)
    xi_end = check_positive("xi", xi_end, allow_zero=True)
    phi = np.array(phi0, dtype=float, copy=True)
    if phi.ndim != 1 or phi.size < 2:
        raise ValueError("phi0 must be a 1-D array of at least 2 cell averages")
    if not (np.all(np.isfinite(phi)) and phi.min() >= 0.0 and phi.max() <= 1.0):
        raise ValueError("phi0 must lie in [0, 1]")
    n = phi.size
    dpsi = 1.0 / n
    op = SegregationOperator(GodunovKernel(flux, Sr), n, dpsi, sch.limiter)
    mass0 = float(np.sum(phi) * dpsi)
    comp = np.zeros_like(phi)
    xi, steps, cancelled = 0.0, 0, False
    smax, saturated = op.kernel.max_speed, False
    t0 = time.perf_counter()
    with np.errstate(under="ignore"):  # gradual underflow of tiny slopes is harmless
        while xi < xi_end * (1.0 - 1e-15):
            # the local bound can never exceed the global one: once it is reached, stop
            # evaluating it (the pure phases at the walls make this happen within steps)
            s = smax if saturated else op.max_speed(phi)
            saturated = saturated or s >= smax
            dxi = xi_end - xi if s == 0.0 else min(nu * dpsi / s, xi_end - xi)
            if sch.rk == "hancock":
                kahan_add(phi, comp, op.hancock_increment(phi, dxi))
            else:
                kahan_add(phi, comp, ssp_increment(lambda v, h=dxi: h * op(v), phi, sch.rk))
            xi += dxi
            steps += 1
            if max_steps is not None and steps > max_steps:
                raise ValueError(f"max_steps={max_steps} exceeded at xi={xi:g}")
            if progress is not None and steps % 200 == 0 and progress(xi / xi_end) is False:
                cancelled = True
                break
    runtime = time.perf_counter() - t0
    mass = float(np.sum(phi) * dpsi)
    hist = {"cancelled": cancelled}
    return MarchResult(phi, steps, xi, runtime, mass0, mass, sch.name, hist)
