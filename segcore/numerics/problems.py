"""The named finite-volume problems behind ``segcore solve``, the sweeps and the benchmarks.

Each runner takes plain keyword parameters and returns a JSON-ready dict with
``runtime_s``, ``steps``, ``l1_error`` (``None`` where no exact solution exists), ``mass_drift``,
``min_phi``, ``max_phi``, ``exact_time_s`` and the final profile or field:

- ``homogeneous`` / ``graded``: the ξ-march of part 2 §5/§6 against the exact solutions;
- ``shearbox``: part 3 (3.2)–(3.3); with D_r = 0 against the exact graded solution (ξ = t̂/H),
  with D_r > 0 the distance ``l1_steady`` to the steady profile (3.14) is reported;
- ``breaking-wave``: the 2D belt solve of part 4 (1.1) against the exact steady wave, in L1
  over the solver's domain after aligning the wave position (the steady position is neutral).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from scipy import optimize

from ..flux import Flux, make_flux
from ..profiles import parse_profile
from .march import check_cells, inflow_cells, march_xi
from .reference import cell_mean, l1_error, steady_profile_cells
from .schemes import DEFAULT_SCHEME
from .shearbox import box_height, solve_shearbox
from .solver2d import solve_2d

__all__ = ["PROBLEMS", "run_problem", "resolve_flux", "exact_inflow"]

PROBLEMS = ("homogeneous", "graded", "shearbox", "breaking-wave")


def resolve_flux(
    gamma: float | None = None, family: str | None = None, r: float | None = None
) -> Flux:
    """A flux from ``gamma`` (cubic) or a registry ``family`` with its parameters."""
    family = family or "cubic"
    if family in ("cubic", "quartic") and gamma is None:
        raise ValueError(f"gamma is required for the {family} flux (a number in [0, 1])")
    return make_flux(family, gamma=gamma, r=r)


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
        "cancelled": bool(res.history.get("cancelled", False)),
    }


def _inflow(problem, value, Sr, xi, n, flux, scheme, cfl, progress=None):
    phi0 = inflow_cells(problem, value, n)
    res = march_xi(flux, Sr, phi0, xi, scheme, cfl, progress=progress)
    t0 = time.perf_counter()
    sol = exact_inflow(problem, value, Sr, flux)
    ref = cell_mean(lambda p: sol.phi(xi, p), n, 0.0, 1.0)
    t_exact = time.perf_counter() - t0
    out = _summary(res, l1_error(res.phi, ref), t_exact)
    out["structure"] = sol.structure
    psi = (np.arange(n) + 0.5) / n
    out["profile"] = {"xi": xi, "psi": psi, "phi": res.phi, "phi_exact": ref}
    return out


def run_problem(
    problem: str,
    *,
    n: int = 200,
    scheme: str = DEFAULT_SCHEME,
    cfl: float | None = None,
    gamma: float | None = None,
    family: str | None = None,
    r: float | None = None,
    Sr: float = 1.0,
    phi0: float | None = None,
    psiA: float | None = None,
    xi: float | None = None,
    Phi: float | None = None,
    Dr: float = 0.0,
    t: float | None = None,
    theta_max: float = 30.0,
    alpha: float | None = None,
    profile: str | None = None,
    Hup: float = 0.9,
    Hdown: float = 0.1,
    nx: int | None = None,
    x0: float | None = None,
    x1: float | None = None,
    snapshots: int = 0,
    progress=None,
) -> dict[str, Any]:
    """Run one named problem (see the module docstring); returns the JSON-ready result."""
    n = check_cells(n)
    if problem not in PROBLEMS:
        raise ValueError(f"problem must be one of {', '.join(PROBLEMS)}, got {problem!r}")
    flux = resolve_flux(gamma, family, r)
    if problem in ("homogeneous", "graded"):
        key, val = ("phi0", phi0) if problem == "homogeneous" else ("psiA", psiA)
        if val is None:
            raise ValueError(f"{key} is required (a number in [0, 1])")
        if xi is None:
            raise ValueError("xi is required (a number >= 0)")
        out = _inflow(problem, val, Sr, xi, n, flux, scheme, cfl, progress)
        out["params"] = {key: val, "Sr": Sr, "xi": xi, **flux.params, "family": flux.name}
        return out
    if problem == "shearbox":
        if Phi is None:
            raise ValueError("Phi is required (a number in [0, 1])")
        if t is None:
            raise ValueError("t is required (a number >= 0)")
        H = box_height(theta_max)
        res = solve_shearbox(
            flux, Sr, Dr, Phi, t, n, H=H, scheme=scheme, cfl=cfl, snapshots=snapshots,
            progress=progress,
        )  # fmt: skip
        t0 = time.perf_counter()
        l1 = l1s = None
        if Dr == 0.0:
            sol = exact_inflow("graded", 1.0 - Phi, Sr, flux)
            ref = cell_mean(lambda z: sol.phi(t / H, z / H), n, 0.0, H)
            l1 = l1_error(res.phi, ref, H)
        else:
            ref = steady_profile_cells(flux, Sr, Dr, Phi, H, n)
            l1s = l1_error(res.phi, ref, H)
        out = _summary(res, l1, time.perf_counter() - t0)
        out["l1_steady"] = l1s
        out["params"] = {"Phi": Phi, "Sr": Sr, "Dr": Dr, "t": t, "H": H, **flux.params}
        out["profile"] = {"t": t, "z": res.history["z"], "phi": res.phi, "phi_reference": ref}
        if snapshots:
            out["history"] = {"t": res.history["t"], "phi": res.history["phi"]}
        return out
    # breaking wave
    if t is None:
        raise ValueError("t is required (a number >= 0)")
    prof = parse_profile(profile) if profile is not None else parse_profile(
        f"linear:{0.5 if alpha is None else alpha}"
    )  # fmt: skip
    from ..waves.breaking import breaking_wave

    t0 = time.perf_counter()
    sol = breaking_wave(flux=flux, profile=prof, Hup=Hup, Hdown=Hdown, Sr=Sr)
    t_build = time.perf_counter() - t0
    xa, xb = sol.x_range(margin=0.6)
    x0 = xa if x0 is None else x0
    x1 = xb if x1 is None else x1
    nx = 2 * n if nx is None else check_cells(nx, "nx", 4)
    res = solve_2d(
        flux, prof, Sr, t, nx, n, Dr=Dr, x0=x0, x1=x1, bc="belt", Hup=Hup, Hdown=Hdown,
        scheme=scheme, cfl=cfl, snapshots=snapshots, progress=progress,
    )  # fmt: skip
    t0 = time.perf_counter()
    l1, shift, ref = wave_l1(sol, res.phi, x0, x1) if Dr == 0.0 else (None, None, None)
    out = _summary(res, l1, t_build + time.perf_counter() - t0)
    out["structure"] = sol.structure
    out["shift"] = shift
    out["params"] = {"Sr": Sr, "Dr": Dr, "t": t, "Hup": Hup, "Hdown": Hdown,
                     "profile": prof.spec(), **flux.params}  # fmt: skip
    out["field"] = {"x": res.history["x"], "z": res.history["z"], "phi": res.phi,
                    "phi_exact": ref}  # fmt: skip
    if snapshots:
        out["history"] = {"t": res.history["t"], "phi": res.history["phi"]}
    return out


def wave_l1(sol, phi: np.ndarray, x0: float, x1: float, sub: int = 4):
    """L1 distance (over the domain) to the exact wave, minimised over a shift in x.

    Returns (l1, shift, exact cell averages at that shift).
    """
    nz, nx = phi.shape
    dx, dz = (x1 - x0) / nx, 1.0 / nz
    g = (np.arange(sub) + 0.5) / sub
    xs = x0 + dx * (np.arange(nx)[:, None] + g[None, :]).ravel()
    zs = dz * (np.arange(nz)[:, None] + g[None, :]).ravel()

    def avg(shift: float) -> np.ndarray:
        f = sol.phi_xz(xs[None, :] - shift, zs[:, None])
        return f.reshape(nz, sub, nx, sub).mean(axis=(1, 3))

    def err(shift: float) -> float:
        return float(np.sum(np.abs(avg(shift) - phi)) * dx * dz)

    span = 0.25 * (x1 - x0)
    grid = np.linspace(-span, span, 41)
    best = grid[int(np.argmin([err(s) for s in grid]))]
    h = grid[1] - grid[0]
    r = optimize.minimize_scalar(err, bounds=(best - h, best + h), method="bounded",
                                 options={"xatol": 1e-4 * dx})  # fmt: skip
    return float(r.fun), float(r.x), avg(float(r.x))
