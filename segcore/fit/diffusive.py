"""Fitting the remixing number D_r: least squares on the diffusive inflow march.

Gajjar (2016, thesis), part 2 §5 (homogeneous inflow) and §6 (normally graded inflow) with
the diffusive remixing of part 3, (3.2): in streamfunction coordinates

    φ_ξ + (−S_r F(φ))_ψ = (D_r φ_ψ)_ψ,   zero total flux through ψ = 0 and 1,

whose D_r = 0 limit is the exact solution fitted by :func:`segcore.fit.fit`.  With D_r > 0
there is no closed form: φ(x, z) is the finite-volume ξ-march of
:class:`segcore.fit.diffusive_model.DiffusiveModel`.

The field is smooth in the parameters once D_r > 0 (no shocks, only layers), so a bounded
trust-region least-squares solver (:func:`scipy.optimize.least_squares`) is used, started
from the exact D_r = 0 fit and the two best of a short scan of D_r.  D_r enters through
t = √(D_r x_max) ≥ 0 (a diffusion length: the field depends smoothly on t at t = 0, while it
depends on D_r like √D_r).  The 95 % intervals are profile-likelihood intervals
{θ_j : RSS_p(θ_j) ≤ RSS + σ² F₀.₉₅(1, n − k)} (σ the noise level of clipped measurements),
each profile point a least-squares fit of the other parameters, warm-started from the
previous one.  The number of marches is
bounded before the first one (:func:`march_budget`) and the estimated work
(:func:`segcore.budget.estimate_march`) is refused over :data:`MAX_WORK`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
from scipy import optimize, stats

from .._typing import FloatArray
from ..budget import STEP_COST, estimate_march
from ..flux import make_flux
from ..numerics import kernels
from ..params import check_integer
from ..profiles import VelocityProfile
from .api import aic
from .data import FitData
from .diffusive_model import (
    N_CELLS,
    N_CELLS_NUMPY,
    SCHEME,
    DiffusiveFitResult,
    DiffusiveModel,
)
from .estimate import Counter, budget, fit_point, noise_level
from .model import Model

__all__ = [
    "fit_diffusive",
    "march_budget",
    "DR_SCAN",
    "N_STARTS",
    "MAX_WORK",
    "COMPILED_FACTOR",
    "NUMPY_FACTOR",
]


#: D_r x_max of the scan that starts the search (at the D_r = 0 estimate).  Not 0: a start
#: on the bound t = 0 can stay in the basin of the D_r = 0 estimate (graded inflow, one data
#: set in 30: rms 0.099 instead of 0.015 from every other start).
DR_SCAN = (1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3)
#: Least-squares fits from the best scan points (the least RSS is kept).
N_STARTS = 2
#: Forward-difference step of the Jacobian, in internal coordinates (O(1) each).
DIFF_H = 1e-3
#: Most residual evaluations of the main least-squares fit.
MAX_NFEV = 40
#: Most residual evaluations of one profile point's fit.
PROFILE_NFEV = 10
#: Most profile points per side of an interval.
PROFILE_EVALS = 8
#: Accepted relative miss of the profile RSS at an interval end.
PROFILE_TOL = 0.05
#: Limit of the estimated work of a diffusive fit, in work units of :mod:`segcore.budget`
#: (nominally 10 ns each: 25 min for the worst case of every stage at the top of the S_r
#: window; a typical fit takes about an eighth of the bounded number of marches).
MAX_WORK = 1.5e11
#: Time of a march per nominal unit on the compiled kernels (measured: 1.7 ms for 685 steps of
#: 128 cells, cubic flux, against 3.6e6 units = 36 ms nominal; rounded up) …
COMPILED_FACTOR = 0.1
#: … and on the numpy operators (measured: 155 ms for 945 steps of 128 cells, quartic flux,
#: against 5.0e6 units = 50 ms nominal).
NUMPY_FACTOR = 3.0


def march_budget(k: int, free_dr: bool, intervals: bool) -> int:
    """Most marches of a diffusive fit with ``k`` free parameters (D_r included if free).

    The D_r scan (:data:`DR_SCAN`, if D_r is free); the main fit (:data:`N_STARTS` of them
    if D_r is free), :data:`MAX_NFEV` evaluations of k + 1 marches (the residual and k
    forward differences) and one check;
    with ``intervals``, the k + 1 marches of the linearised standard errors and, per
    parameter and side, :data:`PROFILE_EVALS` profile fits of :data:`PROFILE_NFEV`
    evaluations of k marches and one check each.
    """
    n = len(DR_SCAN) + (N_STARTS - 1) * (MAX_NFEV * (k + 1) + 1) if free_dr else 0
    n += MAX_NFEV * (k + 1) + 1
    per_side = PROFILE_EVALS * (PROFILE_NFEV * k + 1)
    return n + (k + 1 + 2 * k * per_side if intervals else 0)


def _work(model: DiffusiveModel, x: FloatArray, marches: int) -> float:
    """Estimated work of ``marches`` marches at the top of the S_r window (scaled by
    :data:`COMPILED_FACTOR` or :data:`NUMPY_FACTOR`, the measured time per nominal unit)."""
    lo, hi = model.bounds()
    p = model.to_params(hi)
    fp = model.base.fparam
    flux = make_flux(model.family, **({} if fp is None else {fp.name: p[fp.name]}))
    nodes = model.nodes(x)
    one = estimate_march(model.n_cells, float(nodes[-1]), p["Sr"], flux, SCHEME)
    factor = COMPILED_FACTOR if kernels.backend(flux) == "numba" else NUMPY_FACTOR
    return factor * marches * (one + STEP_COST * nodes.size)


class _Objective:
    """Residuals and forward-difference Jacobian of the free coordinates of ``u``."""

    def __init__(self, model: DiffusiveModel, x: FloatArray, psi: FloatArray, y: FloatArray,
                 counter: Counter) -> None:  # fmt: skip
        self.model, self.x, self.psi, self.y, self.counter = model, x, psi, y, counter
        self.lo, self.hi = model.bounds()

    def residual(self, u: FloatArray) -> FloatArray:
        before = self.model.n_solves
        r = self.model.predict_u(u, self.x, self.psi) - self.y
        self.counter.tick(self.model.n_solves - before)
        return r

    def rss(self, u: FloatArray) -> float:
        r = self.residual(u)
        return float(r @ r)

    def fit(self, u0: FloatArray, free: FloatArray, max_nfev: int) -> tuple[FloatArray, float]:
        """Least squares over ``u[free]`` from ``u0``, the rest fixed: (u, RSS)."""
        u0 = np.clip(u0, self.lo, self.hi)
        if not free.any():
            return u0, self.rss(u0)

        def full(v: FloatArray) -> FloatArray:
            u = u0.copy()
            u[free] = v
            return u

        def jac(v: FloatArray) -> FloatArray:
            u = full(v)
            r0 = self.residual(u)
            cols = []
            for d in np.flatnonzero(free):
                h = DIFF_H if u[d] + DIFF_H <= self.hi[d] else -DIFF_H
                up = u.copy()
                up[d] += h
                cols.append((self.residual(up) - r0) / h)
            return np.stack(cols, axis=1)

        res = optimize.least_squares(
            lambda v: self.residual(full(v)), u0[free], jac=jac, method="trf",
            bounds=(self.lo[free], self.hi[free]), max_nfev=max_nfev, ftol=1e-7, xtol=1e-7,
        )  # fmt: skip
        u = np.clip(full(res.x), self.lo, self.hi)
        return u, self.rss(u)


def _crit(rss: float, sigma: float, n: int, k: int) -> float:
    """Profile RSS at a 95 % interval end: RSS + σ² F₀.₉₅(1, n − k).

    σ is the noise level of measurements clipped to [0, 1] (a censored normal,
    :func:`segcore.fit.estimate.noise_level`): RSS/(n − k) underestimates it where the
    field is pure and clipped values carry less than the full noise.
    """
    return rss + sigma**2 * float(stats.f.ppf(0.95, 1, max(n - k, 1)))


def _profile_end(obj: _Objective, u_hat: FloatArray, rss: float, free: FloatArray, d: int,
                 side: int, step: float, crit: float) -> float:  # fmt: skip
    """One end of the profile-likelihood interval of coordinate ``d`` (``side`` = ±1).

    Profile points are the least-squares fits of the other free coordinates at u_d = a,
    warm-started from the previous point; a is moved by the quadratic model
    RSS_p(a) ≈ RSS + c (a − û_d)² through the last point, inside the bracket once the
    crossing is bracketed, until RSS_p is within :data:`PROFILE_TOL` of ``crit``.
    """
    bound = float(obj.hi[d] if side > 0 else obj.lo[d])
    if (bound - u_hat[d]) * side <= 0.0:
        return bound
    inner = free.copy()
    inner[d] = False
    gap = crit - rss
    inside, outside = 0.0, math.inf  # distances from û_d known inside / outside the interval
    dist = min(step, abs(bound - u_hat[d]))
    warm = u_hat.copy()
    for _ in range(PROFILE_EVALS):
        u = warm.copy()
        u[d] = u_hat[d] + side * dist
        u, r = obj.fit(u, inner, PROFILE_NFEV)
        excess = r - rss
        if excess <= gap:
            inside, warm = dist, u
        else:
            outside = dist
        if abs(excess - gap) <= PROFILE_TOL * gap:
            return float(u_hat[d] + side * dist)
        if excess <= gap and dist >= abs(bound - u_hat[d]):
            return bound  # the profile stays under the threshold up to the bound
        guess = dist * math.sqrt(gap / excess) if excess > 0 else 4.0 * dist
        hi_d = min(outside, abs(bound - u_hat[d]), 4.0 * dist)
        lo_d = inside
        dist = guess if lo_d < guess < hi_d else 0.5 * (lo_d + hi_d)
    last = 0.5 * (inside + outside) if math.isfinite(outside) else dist
    return float(u_hat[d] + side * last)


def _intervals(obj: _Objective, u_hat: FloatArray, rss: float, free: FloatArray, jac_sd: FloatArray,
               n: int) -> dict[str, tuple[float, float] | None]:  # fmt: skip
    """Profile-likelihood 95 % intervals of the free coordinates, as physical values."""
    model = obj.model
    k = int(free.sum())
    crit = _crit(rss, noise_level(obj.residual(u_hat) + obj.y, obj.y, k), n, k)
    out: dict[str, tuple[float, float] | None] = {name: None for name in model.names}
    width = obj.hi - obj.lo
    for d in np.flatnonzero(free):
        step = float(np.clip(2.0 * jac_sd[d], 1e-3 * width[d], 0.25 * width[d]))
        ends = [_profile_end(obj, u_hat, rss, free, int(d), s, step, crit) for s in (-1, 1)]
        lo_u, hi_u = u_hat.copy(), u_hat.copy()
        lo_u[d], hi_u[d] = ends
        name = model.names[d]
        out[name] = (model.to_params(lo_u)[name], model.to_params(hi_u)[name])
    return out


def _linear_sd(obj: _Objective, u: FloatArray, free: FloatArray, rss: float, n: int) -> FloatArray:
    """Standard errors σ²(JᵀJ)⁻¹ of the free coordinates at ``u`` (steps of the profiles)."""
    r0 = obj.residual(u)
    sd = np.full(u.size, 0.05)
    idx = np.flatnonzero(free)
    jac = np.empty((r0.size, idx.size))
    for c, d in enumerate(idx):
        h = DIFF_H if u[d] + DIFF_H <= obj.hi[d] else -DIFF_H
        up = u.copy()
        up[d] += h
        jac[:, c] = (obj.residual(up) - r0) / h
    sigma2 = rss / max(n - idx.size, 1)
    cov = np.linalg.pinv(jac.T @ jac) * sigma2
    sd[idx] = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    return sd


def fit_diffusive(
    problem: str,
    data: FitData,
    profile: VelocityProfile,
    family: str,
    Dr: float | str,
    *,
    n_grid: int = 7,
    intervals: bool = True,
    n_cells: int | None = None,
    progress: Callable[[float], bool | None] | None = None,
) -> DiffusiveFitResult:
    """Fit the diffusive inflow march, D_r fitted (``Dr="fit"``) or fixed (a number > 0).

    The exact D_r = 0 fit (:func:`segcore.fit.estimate.fit_point`, ``n_grid`` nodes per
    axis) gives the start and the S_r window; ``n_cells`` defaults to :data:`N_CELLS`
    (:data:`N_CELLS_NUMPY` for a family without compiled kernels); the work of the marches is estimated and
    refused over :data:`MAX_WORK` (``ValueError`` naming ``Dr``) before the first march.
    Called by :func:`segcore.fit.fit` (which validates the other arguments).
    """
    t0 = time.perf_counter()
    free_dr = Dr == "fit"
    x_max = float(np.max(data.x))
    exact = Model(problem, family, profile, x_max=x_max)
    if n_cells is None:
        fp = exact.fparam
        probe = make_flux(family, **({} if fp is None else {fp.name: float(fp.default)}))
        n_cells = N_CELLS if kernels.backend(probe) == "numba" else N_CELLS_NUMPY
    n_cells = check_integer("n_cells", n_cells, 16, 2000)
    psi = profile.psi(data.z)
    free = np.array([True] * exact.k + [free_dr])
    n_marches = march_budget(int(free.sum()), free_dr, intervals)
    counter = Counter(budget(exact.k, n_grid, fine=False) + n_marches, progress)
    u0, rss0 = fit_point(exact, data.x, psi, data.phi, n_grid, counter)
    model = DiffusiveModel(problem, family, profile, x_max, n_cells, sr_centre=float(u0[-1]))
    work = _work(model, data.x, n_marches)
    if not work <= MAX_WORK:
        raise ValueError(
            f"Dr: the diffusive fit ({n_marches} marches of {n_cells} cells to x = {x_max:.4g}, "
            f"S_r up to {model.to_params(model.bounds()[1])['Sr']:.3g}) would take {work:.3g} "
            f"work units, over the limit {MAX_WORK:.3g}"
        )
    obj = _Objective(model, data.x, psi, data.phi, counter)
    starts = [np.append(u0, 0.0 if free_dr else math.sqrt(float(Dr) * x_max))]
    if free_dr:  # the best of a short scan of D_r at the D_r = 0 estimate
        scan = [np.append(u0, math.sqrt(s)) for s in DR_SCAN]
        starts = sorted(scan, key=obj.rss)[:N_STARTS]
    u_hat, rss = min((obj.fit(st, free, MAX_NFEV) for st in starts), key=lambda f: f[1])
    ci: dict[str, tuple[float, float] | None] = {name: None for name in model.names}
    if intervals:
        sd = _linear_sd(obj, u_hat, free, rss, data.n)
        ci = _intervals(obj, u_hat, rss, free, sd, data.n)
    k = int(free.sum())
    params = model.to_params(u_hat)
    if not free_dr:
        params["Dr"] = float(Dr)
    return DiffusiveFitResult(
        problem, family, profile, params, ci, math.sqrt(rss / data.n), aic(rss, data.n, k),
        data.n, 0, exact.n_solves, time.perf_counter() - t0, x_max=x_max,
        Dr_fixed=not free_dr, n_marches=model.n_solves, n_cells=n_cells,
        start={"params": exact.to_params(u0), "residual_rms": math.sqrt(rss0 / data.n)},
    )  # fmt: skip
