"""The work budget: the cost of a computation, estimated before it starts.

Every entry point that can be made arbitrarily expensive by its inputs (the number of
points of a profile, a raster, a set of particle paths, a finite-volume solve of part 2
(4.3), part 3 (3.2)–(3.3) or part 4 (1.1), a sweep, the cone simulation of part 5 §5.4)
first computes an estimate of its cost in *work units* with an ``estimate_*`` function of
this module, then calls :func:`check_work`.  Over the limit (:data:`DEFAULT_MAX_WORK`
unless ``max_work=`` / ``--max-work`` raises it on purpose) it raises ``ValueError`` naming
the parameter that makes it expensive and the limit — before any array is allocated.

One work unit is about one floating-point update of one cell (or one evaluation of an
elementary function of one point), roughly 10 ns on one core.  The constants below convert
the other costs into it:

- an exact concentration φ(ξ, ψ) costs :data:`EXACT_POINT_COST` units per point (region
  masks and closed forms, or vectorised bracketed root solves for a general flux; a few
  tens of arrays of the points' size in memory);
- a finite-volume cell costs :data:`CELL_SETUP_COST` units once (its share of the arrays)
  plus one unit per stage per step, and every step costs :data:`STEP_COST` units of fixed
  overhead (its array operations on however few cells); the step counts are the solvers' own
  CFL bounds, which are upper bounds because the local wave speed never exceeds the global one.

The default limit, 2·10⁸ units, is a few seconds of computation and well under 1 GB of
memory on one core.
"""

from __future__ import annotations

import math
from typing import Any

from .params import check_number

__all__ = [
    "DEFAULT_MAX_WORK",
    "MAX_WORK_LIMIT",
    "EXACT_POINT_COST",
    "CELL_SETUP_COST",
    "STEP_COST",
    "CONE_STEP_COST",
    "check_max_work",
    "check_work",
    "estimate_points",
    "estimate_raster",
    "estimate_paths",
    "estimate_march",
    "estimate_shearbox",
    "estimate_wave2d",
    "estimate_fv",
    "estimate_sweep",
    "estimate_cone_sim",
]

#: The default limit of one computation, in work units.
DEFAULT_MAX_WORK = 2e8
#: The largest limit that may be asked for (``max_work`` above it is refused).
MAX_WORK_LIMIT = 1e13
#: Work units per exact φ evaluation.
EXACT_POINT_COST = 100.0
#: Work units per finite-volume cell for its arrays (allocated once).
CELL_SETUP_COST = 50.0
#: Fixed work units of one time step (its few dozen array operations).
STEP_COST = 5000.0
#: Fixed work units of one step of the cone simulation (about a hundred array operations).
CONE_STEP_COST = 20000.0

_STAGES = {"euler": 1, "ssprk2": 2, "ssprk3": 3, "hancock": 2}


def check_max_work(max_work: Any) -> float:
    """``max_work`` validated (``None`` gives the default), else ``ValueError``."""
    if max_work is None:
        return DEFAULT_MAX_WORK
    return check_number("max_work", max_work, 1.0, MAX_WORK_LIMIT)


def check_work(work: float, name: str, max_work: Any = None) -> float:
    """``work`` if within the limit, else ``ValueError`` naming ``name`` and the limit.

    Parameters
    ----------
    work : float
        The estimate (from an ``estimate_*`` function).
    name : str
        The parameter that makes the computation expensive (``"n"``, ``"t"``, ``"grid"``…).
    max_work : float, optional
        The limit; :data:`DEFAULT_MAX_WORK` when omitted.
    """
    limit = check_max_work(max_work)
    if not (work <= limit):  # also refuses a NaN estimate
        raise ValueError(
            f"{name}: the estimated work {work:.3g} exceeds the limit max_work = {limit:.3g} "
            f"(reduce {name}, or raise max_work / --max-work up to {MAX_WORK_LIMIT:.0e})"
        )
    return work


def estimate_points(n: float, cost: float = EXACT_POINT_COST) -> float:
    """Work of ``n`` exact φ evaluations (a profile of ``n`` points)."""
    return float(n) * cost


def estimate_raster(nx: float, nz: float) -> float:
    """Work of an ``nx`` × ``nz`` raster of exact φ."""
    return float(nx) * float(nz) * EXACT_POINT_COST


def estimate_paths(n_paths: float, n_samples: float, pieces: int = 6) -> float:
    """Work of ``n_paths`` particle paths of at most ``pieces`` pieces of ``n_samples``."""
    return float(n_paths) * float(n_samples) * pieces * EXACT_POINT_COST


def _steps(extent: float, rate: float, cfl: float) -> float:
    """CFL bound on the step count: ``extent × rate / cfl`` rounded up, plus one."""
    if extent <= 0.0 or rate <= 0.0:
        return 1.0
    return math.ceil(min(extent * rate / cfl, 1e300)) + 1.0


def _scheme(scheme: str, cfl: float | None) -> tuple[int, float]:
    from .numerics.schemes import check_cfl, parse_scheme

    sch = parse_scheme(scheme)
    return _STAGES.get(sch.rk, 3), check_cfl(cfl, sch)


def estimate_march(
    n: int, xi: float, Sr: float, flux: Any, scheme: str, cfl: float | None = None
) -> float:
    """Work of the ξ-march of part 2 (4.3) on ``n`` cells to ``xi``.

    The step is at least ``cfl·Δψ / (S_r max|F′|)``, Δψ = 1/n.
    """
    stages, nu = _scheme(scheme, cfl)
    steps = _steps(xi, Sr * float(flux.max_abs_dF) * n, nu)
    return n * (CELL_SETUP_COST + stages * steps) + STEP_COST * steps + estimate_points(n)


def estimate_shearbox(
    n: int, t: float, Sr: float, flux: Any, H: float, scheme: str, cfl: float | None = None,
    snapshots: int = 0,
) -> float:  # fmt: skip
    """Work of the shear-box solve of part 3 (3.2)–(3.3) on ``n`` cells of a box of height H.

    The step is at least ``cfl·Δz / (S_r max|F′|)``, Δz = H/n (the diffusion is implicit).
    """
    stages, nu = _scheme(scheme, cfl)
    steps = _steps(t, Sr * float(flux.max_abs_dF) * n / H, nu) + snapshots
    work = n * (CELL_SETUP_COST + stages * steps + snapshots) + STEP_COST * steps
    return work + estimate_points(n)


def estimate_wave2d(
    nx: int, nz: int, t: float, Sr: float, flux: Any, umax: float, length: float,
    scheme: str, cfl: float | None = None, snapshots: int = 0,
) -> float:  # fmt: skip
    """Work of the 2D breaking-wave solve of part 4 (1.1) on ``nx`` × ``nz`` cells.

    The step is at least ``cfl / (umax/Δx + S_r max|F′|/Δz)`` with Δx = length/nx and
    Δz = 1/nz; ``umax`` bounds |u − u_wave| over the depth (the belt frame of (1.1)).
    """
    stages, nu = _scheme(scheme, cfl)
    rate = umax * nx / length + Sr * float(flux.max_abs_dF) * nz
    steps = _steps(t, rate, nu) + snapshots
    cells = float(nx) * float(nz)
    work = cells * (CELL_SETUP_COST + stages * steps + snapshots) + STEP_COST * steps
    return work + estimate_raster(nx, nz)


def estimate_fv(problem: str, **kw: Any) -> float:
    """Work of one :func:`segcore.numerics.problems.run_problem` call with keywords ``kw``.

    Raises ``ValueError`` (from the declarations and the solvers' checks) on invalid input.
    """
    from .flux import resolve_flux

    n = int(kw.get("n", 200))
    scheme = kw.get("scheme") or "muscl-vanleer"
    cfl = kw.get("cfl")
    flux = resolve_flux(family=kw.get("family"), gamma=kw.get("gamma"), r=kw.get("r"))
    Sr = float(kw.get("Sr", 1.0))
    if problem in ("homogeneous", "graded"):
        return estimate_march(n, float(kw.get("xi") or 0.0), Sr, flux, scheme, cfl)
    t = float(kw.get("t") or 0.0)
    snaps = int(kw.get("snapshots") or 0)
    if problem == "shearbox":
        from .numerics.shearbox import box_height

        H = box_height(kw.get("theta_max", 30.0))
        return estimate_shearbox(n, t, Sr, flux, H, scheme, cfl, snaps)
    if problem == "breaking-wave":
        nx = int(kw.get("nx") or 2 * n)
        umax, length = _wave_scales(kw, flux)
        return estimate_wave2d(nx, n, t, Sr, flux, umax, length, scheme, cfl, snaps)
    raise ValueError(
        f"problem must be homogeneous, graded, shearbox or breaking-wave, got {problem!r}"
    )


def _wave_scales(kw: dict[str, Any], flux: Any) -> tuple[float, float]:
    """(bound on |u − u_wave|, domain length) of a breaking-wave solve.

    Without ``x0``/``x1`` the domain is the one the solver takes: the exact wave's extent
    with a margin of 0.6 of its length (its length scales as 1/S_r).
    """
    import numpy as np

    from .numerics.solver2d import wave_speed
    from .profiles import parse_profile
    from .waves.breaking import breaking_wave

    spec = kw.get("profile") or f"linear:{0.5 if kw.get('alpha') is None else kw['alpha']}"
    prof = parse_profile(spec)
    u_frame = wave_speed(prof, kw.get("Hup", 0.9), kw.get("Hdown", 0.1))
    # a cell average of u − u_wave lies between the extremes of u − u_wave over the depth
    # (u is monotone: the end points z = 0, 1 are among the samples)
    umax = float(np.max(np.abs(prof.u(np.linspace(0.0, 1.0, 2001)) - u_frame)))
    x0, x1 = kw.get("x0"), kw.get("x1")
    if x0 is None or x1 is None:
        sol = breaking_wave(flux=flux, profile=prof, Hup=kw.get("Hup", 0.9),
                            Hdown=kw.get("Hdown", 0.1), Sr=kw.get("Sr", 1.0))  # fmt: skip
        xa, xb = sol.x_range(margin=0.6)
        x0 = xa if x0 is None else x0
        x1 = xb if x1 is None else x1
    return umax, float(x1 - x0)


def estimate_sweep(per_run: list[float]) -> float:
    """Work of a sweep: the sum of its runs' estimates."""
    return float(sum(per_run))


def estimate_cone_sim(n: int, t: float, dt_out: float, speed: float, dr: float,
                      cfl: float, order: int) -> float:  # fmt: skip
    """Work of the cone simulation of part 5 §5.4 on ``n`` cells to time ``t``.

    ``speed`` is a characteristic wave speed |u| + √(g h cos ζ) (m/s); the step is taken
    as ``cfl·Δr / (2 speed)``: the solver stops with ``ValueError`` if it needs more steps.
    """
    steps = _steps(t, 2.0 * speed / dr, cfl)
    snaps = math.floor(t / dt_out) + 2
    return n * (CELL_SETUP_COST + 4 * order * steps + 2 * snaps) + CONE_STEP_COST * steps
