"""High-order march in ξ for the steady inflow problems of Gajjar & Gray (2014), part 2.

Solves φ_ξ + (−S_r F(φ))_ψ = (D_r φ_ψ)_ψ ((4.3) of part 2, where D_r = 0) on ψ ∈ [0, 1]
from the inflow ξ = 0, with no flux through the base and the free surface ((2.21), part 2).  ξ plays the part of time.
The discretisation is the conservative MUSCL/Godunov operator of
:mod:`segcore.numerics.muscl` (implicit diffusion when D_r > 0) with an SSP Runge–Kutta step
whose size is chosen from the local wave-speed bound (CFL-adaptive); the last step lands on
``xi_end`` (:mod:`segcore.numerics.column`).

The inflow cell averages for the two problems of part 2 are :func:`inflow_cells`: a
homogeneous mixture φ₀ (§5) or a normally graded one, large below ψ_A and small above (§6).
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray
from ..flux import Flux, check_unit
from .column import solve_column
from .loop import Evolution
from .schemes import DEFAULT_SCHEME, check_cfl, parse_scheme

__all__ = ["march_xi", "inflow_cells", "check_cells", "check_positive"]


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
    *,
    Dr: float = 0.0,
    snapshots: int = 0,
    on_snapshot=None,
) -> Evolution:
    """March cell averages ``phi0`` on N equal cells of ψ ∈ [0, 1] from ξ = 0 to ``xi_end``.

    Solves φ_ξ + (−S_r F(φ))_ψ = (D_r φ_ψ)_ψ with zero total flux through ψ = 0 and 1
    ((4.3) and (2.21) of part 2; the remixing term as in part 3, (3.2)).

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
        ``progress(fraction)`` about every 0.05 s (:func:`segcore.numerics.loop.evolve`);
        returning ``False`` cancels the march (``history['cancelled']``, ``t`` < ``xi_end``).
    Dr : float
        Diffusive remixing D_r ≥ 0 (implicit, a tridiagonal solve per stage).
    snapshots : int
        Store this many evenly spaced profiles in ``history`` (``t``, ``phi``).
    on_snapshot : callable, optional
        ``on_snapshot(xi, phi)`` as each snapshot is stored.

    Returns
    -------
    Evolution
    """
    sch = parse_scheme(scheme)
    nu = check_cfl(cfl, sch)
    Sr = check_positive("Sr", Sr)
    Dr = check_positive("Dr", Dr, allow_zero=True)
    xi_end = check_positive("xi", xi_end, allow_zero=True)
    phi = np.array(phi0, dtype=float, copy=True)
    if phi.ndim != 1 or phi.size < 2:
        raise ValueError("phi0 must be a 1-D array of at least 2 cell averages")
    if not (np.all(np.isfinite(phi)) and phi.min() >= 0.0 and phi.max() <= 1.0):
        raise ValueError("phi0 must lie in [0, 1]")
    return solve_column(flux, Sr, Dr, phi, xi_end, 1.0 / phi.size, sch, nu,
                        snapshots=snapshots, max_steps=max_steps, progress=progress,
                        on_snapshot=on_snapshot)  # fmt: skip
