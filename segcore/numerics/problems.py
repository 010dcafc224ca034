"""The named finite-volume problems behind ``segcore solve``, the sweeps and the benchmarks.

Each runner takes plain keyword parameters and returns a JSON-ready dict with
``runtime_s``, ``steps``, ``l1_error`` (``None`` where no exact solution exists), ``mass_drift``,
``min_phi``, ``max_phi``, ``exact_time_s`` and the final profile or field:

- ``homogeneous`` / ``graded``: the ξ-march of part 2 §5/§6 against the exact solutions
  (with D_r > 0 the diffusive march, ``l1_exact_Dr0`` its distance to the D_r = 0 solution);
- ``shearbox``: part 3 (3.2)–(3.3); with D_r = 0 against the exact graded solution (ξ = t̂/H),
  with D_r > 0 the distance ``l1_steady`` to the steady profile (3.14) is reported;
- ``breaking-wave``: the 2D belt solve of part 4 (1.1) against the exact steady wave, in L1
  over the solver's domain after aligning the wave position (the steady position is neutral).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import optimize

from ..flux import Flux, family_params
from ..flux import resolve_flux as resolve_any
from ..profiles import parse_profile
from .march import check_cells, check_positive, inflow_cells, march_xi
from .reference import cell_mean, l1_error, steady_profile_cells
from .schemes import DEFAULT_SCHEME
from .shearbox import box_height, solve_shearbox
from .solver2d import solve_2d

__all__ = ["PROBLEMS", "RUNNERS", "FVProblem", "register_fv_problem", "run_problem",
           "resolve_flux", "exact_inflow"]  # fmt: skip


def resolve_flux(
    gamma: float | None = None, family: str | None = None, r: float | None = None
) -> Flux:
    """A flux from ``gamma`` (cubic) or a registry ``family`` with its parameters.

    :func:`segcore.flux.resolve_flux` with the parameters the family takes (the solver
    options carry γ and r for every family; the ones a family does not take are unused).
    """
    family = family or "cubic"
    takes = family_params(family)
    if "gamma" in takes and gamma is None:
        raise ValueError(f"gamma is required for the {family} flux (a number in [0, 1])")
    return resolve_any(
        gamma if "gamma" in takes else None, family=family, r=r if "r" in takes else None
    )


def exact_inflow(problem: str, value: float, Sr: float, flux: Flux):
    """The exact Solution of homogeneous (φ₀) or graded (ψ_A) inflow, part 2 §5–6."""
    if problem == "homogeneous":
        from ..inflow.homogeneous import homogeneous

        return homogeneous(value, Sr, flux=flux)
    from ..inflow.graded import graded

    return graded(value, Sr, flux=flux)


def _summary(res, l1: float | None, exact_time: float | None) -> dict[str, Any]:
    return {
        "runtime_s": res.runtime_s,
        "steps": res.steps,
        "l1_error": l1,
        "mass_drift": res.mass_drift,
        "min_phi": res.min_phi,
        "max_phi": res.max_phi,
        "exact_time_s": exact_time,
        "scheme": res.scheme,
        "backend": res.backend,
        "cancelled": bool(res.history.get("cancelled", False)),
    }


@dataclass(frozen=True)
class Common:
    """The validated parameters every problem takes."""

    n: int
    scheme: str
    cfl: float | None
    flux: Flux
    Sr: float
    Dr: float
    snapshots: int
    progress: Callable[[float], bool | None] | None
    on_snapshot: Callable[[float, np.ndarray], None] | None


@dataclass(frozen=True)
class FVProblem:
    """A named finite-volume problem: its runner, its own keywords and the required ones."""

    name: str
    run: Callable[..., dict[str, Any]]
    keys: tuple[str, ...]
    required: dict[str, str]


#: name → :class:`FVProblem` (filled by :func:`register_fv_problem`)
RUNNERS: dict[str, FVProblem] = {}
_COMMON: dict[str, Any] = {"n": 200, "scheme": DEFAULT_SCHEME, "cfl": None, "gamma": None, "family": None,
           "r": None, "Sr": 1.0, "Dr": 0.0, "snapshots": 0}  # fmt: skip


def register_fv_problem(name: str, keys: tuple[str, ...], required: dict[str, str]):
    """Decorator registering ``run(common, **keys)`` as the runner of ``name``."""

    def deco(fn: Callable[..., dict[str, Any]]) -> Callable[..., dict[str, Any]]:
        RUNNERS[name] = FVProblem(name, fn, keys, required)
        return fn

    return deco


def _with_history(out: dict[str, Any], res, snapshots: int) -> dict[str, Any]:
    if snapshots:
        out["history"] = {"t": res.history["t"], "phi": res.history["phi"]}
    return out


def _inflow(problem: str, c: Common, value: float, xi: float) -> dict[str, Any]:
    """The ξ-march of part 2 §5/§6 (with remixing D_r) against the exact D_r = 0 solution."""
    phi0 = inflow_cells(problem, value, c.n)
    res = march_xi(c.flux, c.Sr, phi0, xi, c.scheme, c.cfl, progress=c.progress, Dr=c.Dr,
                   snapshots=c.snapshots, on_snapshot=c.on_snapshot)  # fmt: skip
    t0 = time.perf_counter()
    sol = exact_inflow(problem, value, c.Sr, c.flux)
    ref = cell_mean(lambda p: sol.phi(xi, p), c.n, 0.0, 1.0)
    t_exact = time.perf_counter() - t0
    dist = l1_error(res.phi, ref)
    out = _summary(res, dist if c.Dr == 0.0 else None, t_exact)
    out["l1_exact_Dr0"] = dist  # L1 distance to the exact D_r = 0 solution
    out["structure"] = sol.structure
    psi = (np.arange(c.n) + 0.5) / c.n
    out["profile"] = {"xi": xi, "psi": psi, "phi": res.phi, "phi_exact": ref}
    key = "phi0" if problem == "homogeneous" else "psiA"
    out["params"] = {key: value, "Sr": c.Sr, "Dr": c.Dr, "xi": xi, **c.flux.params,
                     "family": c.flux.name}  # fmt: skip
    return _with_history(out, res, c.snapshots)


@register_fv_problem("homogeneous", ("phi0", "xi"),
                     {"phi0": "a number in [0, 1]", "xi": "a number >= 0"})  # fmt: skip
def _homogeneous(c: Common, phi0: float, xi: float) -> dict[str, Any]:
    return _inflow("homogeneous", c, phi0, xi)


@register_fv_problem("graded", ("psiA", "xi"),
                     {"psiA": "a number in [0, 1]", "xi": "a number >= 0"})  # fmt: skip
def _graded(c: Common, psiA: float, xi: float) -> dict[str, Any]:
    return _inflow("graded", c, psiA, xi)


@register_fv_problem("shearbox", ("Phi", "t", "theta_max"),
                     {"Phi": "a number in [0, 1]", "t": "a number >= 0"})  # fmt: skip
def _shearbox(c: Common, Phi: float, t: float, theta_max: float = 30.0) -> dict[str, Any]:
    """Part 3 (3.2)–(3.3): exact graded solution at D_r = 0, else the steady profile (3.14)."""
    H = box_height(theta_max)
    res = solve_shearbox(c.flux, c.Sr, c.Dr, Phi, t, c.n, H=H, scheme=c.scheme, cfl=c.cfl,
                         snapshots=c.snapshots, progress=c.progress,
                         on_snapshot=c.on_snapshot)  # fmt: skip
    t0 = time.perf_counter()
    l1 = l1s = None
    if c.Dr == 0.0:
        sol = exact_inflow("graded", 1.0 - Phi, c.Sr, c.flux)
        ref = cell_mean(lambda z: sol.phi(t / H, z / H), c.n, 0.0, H)
        l1 = l1_error(res.phi, ref, H)
    else:
        ref = steady_profile_cells(c.flux, c.Sr, c.Dr, Phi, H, c.n)
        l1s = l1_error(res.phi, ref, H)
    out = _summary(res, l1, time.perf_counter() - t0)
    out["l1_steady"] = l1s
    out["params"] = {"Phi": Phi, "Sr": c.Sr, "Dr": c.Dr, "t": t, "H": H, **c.flux.params}
    out["profile"] = {"t": t, "z": res.history["z"], "phi": res.phi, "phi_reference": ref}
    return _with_history(out, res, c.snapshots)


@register_fv_problem("breaking-wave", ("t", "alpha", "profile", "Hup", "Hdown", "nx", "x0", "x1"),
                     {"t": "a number >= 0"})  # fmt: skip
def _breaking_wave(c: Common, t: float, alpha: float | None = None, profile: str | None = None,
                   Hup: float = 0.9, Hdown: float = 0.1, nx: int | None = None,
                   x0: float | None = None, x1: float | None = None) -> dict[str, Any]:  # fmt: skip
    """The 2D belt solve of part 4 (1.1) against the exact steady wave (D_r = 0)."""
    spec = profile if profile is not None else f"linear:{0.5 if alpha is None else alpha}"
    prof = parse_profile(spec)
    from ..waves.breaking import breaking_wave

    t0 = time.perf_counter()
    sol = breaking_wave(flux=c.flux, profile=prof, Hup=Hup, Hdown=Hdown, Sr=c.Sr)
    t_build = time.perf_counter() - t0
    xa, xb = sol.x_range(margin=0.6)
    x0 = xa if x0 is None else x0
    x1 = xb if x1 is None else x1
    nx = 2 * c.n if nx is None else check_cells(nx, "nx", 4)
    res = solve_2d(c.flux, prof, c.Sr, t, nx, c.n, Dr=c.Dr, x0=x0, x1=x1, bc="belt", Hup=Hup,
                   Hdown=Hdown, scheme=c.scheme, cfl=c.cfl, snapshots=c.snapshots,
                   progress=c.progress, on_snapshot=c.on_snapshot)  # fmt: skip
    t0 = time.perf_counter()
    l1, shift, ref = wave_l1(sol, res.phi, x0, x1) if c.Dr == 0.0 else (None, None, None)
    out = _summary(res, l1, t_build + time.perf_counter() - t0)
    out["structure"] = sol.structure
    out["shift"] = shift
    out["params"] = {"Sr": c.Sr, "Dr": c.Dr, "t": t, "Hup": Hup, "Hdown": Hdown,
                     "profile": prof.spec(), **c.flux.params}  # fmt: skip
    out["field"] = {"x": res.history["x"], "z": res.history["z"], "phi": res.phi,
                    "phi_exact": ref}  # fmt: skip
    return _with_history(out, res, c.snapshots)


PROBLEMS = tuple(RUNNERS)


def run_problem(problem: str, *, progress=None, on_snapshot=None, **params: Any) -> dict[str, Any]:
    """Run one named problem of :data:`RUNNERS`; returns the JSON-ready result.

    Parameters
    ----------
    problem : str
        One of :data:`PROBLEMS`.
    progress : callable, optional
        ``progress(fraction)`` about every 0.05 s of work; ``False`` cancels the run.
    on_snapshot : callable, optional
        ``on_snapshot(t, phi)`` as each of the ``snapshots`` states is stored.
    **params
        The common ones (``n``, ``scheme``, ``cfl``, ``gamma``, ``family``, ``r``, ``Sr``,
        ``Dr``, ``snapshots``) and the problem's own (:attr:`FVProblem.keys`); ``None``
        means the default.  Keywords of the other problems are ignored (the CLI passes
        them all); unknown ones raise ``ValueError``.
    """
    if problem not in RUNNERS:
        raise ValueError(f"problem must be one of {', '.join(PROBLEMS)}, got {problem!r}")
    spec = RUNNERS[problem]
    known = set(_COMMON).union(*(p.keys for p in RUNNERS.values()))
    unknown = sorted(set(params) - known)
    if unknown:
        raise ValueError(
            f"unknown parameter(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}"
        )
    for key, what in spec.required.items():
        if params.get(key) is None:
            raise ValueError(f"{key} is required ({what})")
    kw = {k: (params[k] if params.get(k) is not None else d) for k, d in _COMMON.items()}
    common = Common(
        n=check_cells(kw["n"]), scheme=kw["scheme"], cfl=kw["cfl"],
        flux=resolve_flux(kw["gamma"], kw["family"], kw["r"]), Sr=kw["Sr"],
        Dr=check_positive("Dr", kw["Dr"], allow_zero=True),
        snapshots=check_cells(kw["snapshots"], "snapshots", 0, 10**5),
        progress=progress, on_snapshot=on_snapshot,
    )  # fmt: skip
    own = {k: params[k] for k in spec.keys if params.get(k) is not None}
    return spec.run(common, **own)


def wave_l1(sol, phi: np.ndarray, x0: float, x1: float, sub: int = 4):
    """L1 distance (over the domain) to the exact wave, minimised over a shift in x.

    Returns (l1, shift, exact cell averages at that shift).
    """
    nz, nx = phi.shape
    dx, dz = (x1 - x0) / nx, 1.0 / nz

    def avg(shift: float, k: int = sub) -> np.ndarray:
        g = (np.arange(k) + 0.5) / k
        xs = x0 + dx * (np.arange(nx)[:, None] + g[None, :]).ravel()
        zs = dz * (np.arange(nz)[:, None] + g[None, :]).ravel()
        f = sol.phi_xz(xs[None, :] - shift, zs[:, None])
        return f.reshape(nz, k, nx, k).mean(axis=(1, 3))

    def err(shift: float, k: int = sub) -> float:
        return float(np.sum(np.abs(avg(shift, k) - phi)) * dx * dz)

    # the scan brackets the best shift at half the sub-sampling (4× cheaper); its three
    # best shifts are compared on the full sub-sampling, and the bounded search refines it
    span = 0.25 * (x1 - x0)
    grid = np.linspace(-span, span, 41)
    coarse = np.argsort([err(s, max(1, sub // 2)) for s in grid])[:3]
    best = min((grid[i] for i in coarse), key=err)
    h = grid[1] - grid[0]
    r = optimize.minimize_scalar(err, bounds=(best - h, best + h), method="bounded",
                                 options={"xatol": 1e-4 * dx})  # fmt: skip
    return float(r.fun), float(r.x), avg(float(r.x))
