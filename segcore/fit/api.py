"""``segcore.fit.fit``: which γ, inflow and S_r describe a measured field, and which flux.

Fits the exact homogeneous (part 2 §5) or normally graded (part 2 §6) inflow solution of
Gajjar (2016, thesis) to measured φ(x, z) by least squares, with profile-likelihood 95 %
intervals (on axes from a parametric bootstrap), the Akaike information criterion of each flux family and, with
``family="auto"``, the family of least AIC.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..flux import FLUXES
from ..params import check_integer
from ..profiles import VelocityProfile, parse_profile
from ..solution import Solution
from .data import FitData, check_identifiable
from .estimate import Counter, bootstrap, budget, fit_point
from .model import FIT_PROBLEMS, Model
from .profile import profile_intervals

__all__ = ["FitResult", "fit", "fit_homogeneous", "fit_graded", "aic", "MAX_BOOT", "MAX_GRID"]

#: Most bootstrap refits accepted.
MAX_BOOT = 1000
#: Largest grid per axis accepted.
MAX_GRID = 15
#: Standard-normal 97.5 % quantile: the half-width of a 95 % interval in standard errors.
Z95 = 1.959963984540054


def aic(rss: float, n: int, k: int) -> float:
    """AIC of a Gaussian least-squares fit, n ln(RSS/n) + 2(k + 1) (σ counts as a parameter)."""
    return n * math.log(max(rss, 1e-300) / n) + 2.0 * (k + 1)


@dataclass
class FitResult:
    """One fitted family: values, 95 % intervals, residual level and AIC."""

    problem: str
    family: str
    profile: VelocityProfile
    params: dict[str, float]
    ci95: dict[str, tuple[float, float] | None]
    residual_rms: float
    aic: float
    n_data: int
    n_boot: int
    n_solves: int = 0
    runtime_s: float = 0.0
    candidates: list[dict[str, Any]] = field(default_factory=list)
    seed: int = 0
    #: The largest station x of the data (sets the fitted S_r range).
    x_max: float = 1.0
    #: The normal bootstrap intervals û ± 1.96 sd(u*) (kept for comparison; ``ci95`` holds
    #: the profile-likelihood intervals).
    ci95_bootstrap: dict[str, tuple[float, float] | None] = field(default_factory=dict)

    @property
    def model(self) -> Model:
        return Model(self.problem, self.family, self.profile, x_max=self.x_max)

    def solution(self) -> Solution:
        """The exact :class:`Solution` at the fitted parameters."""
        return self.model.solution(self.params, Sr=self.params["Sr"])

    def predict(self, x: Any, z: Any) -> np.ndarray:
        """The fitted φ(x, z)."""
        return self.model.predict(self.params, x, z)

    def to_dict(self) -> dict[str, Any]:
        """The JSON shape of ``segcore fit --json``."""
        out: dict[str, Any] = {"problem": self.problem, "family": self.family}
        out["profile"] = self.profile.spec()
        if "gamma" not in self.params:
            out["gamma"] = None
        for k, v in self.params.items():
            ci = self.ci95.get(k)
            out[k] = {"value": v, "ci95": None if ci is None else list(ci)}
        out.update(
            residual_rms=self.residual_rms, aic=self.aic, n_data=self.n_data,
            n_boot=self.n_boot, seed=self.seed, n_solves=self.n_solves, runtime_s=self.runtime_s,
        )  # fmt: skip
        if self.candidates:
            out["candidates"] = self.candidates
        return out


def _interval(model: Model, u_hat: np.ndarray, boot: np.ndarray) -> dict[str, Any]:
    """Normal bootstrap intervals û ± z·sd(u*) in internal coordinates, within the bounds.

    Not returned as ``ci95`` any more: the coverage study found them too narrow where the
    estimate is far from the truth (``docs/fit.md``); kept as ``ci95_bootstrap``.
    No bias correction: the bootstrap's estimate of the bias, mean(u*) − û, varies too much
    from one data set to the next (the coverage study measured lower coverage with it).
    """
    lo_b, hi_b = model.bounds()
    sd = boot.std(axis=0, ddof=1)
    lo = model.to_params(np.clip(u_hat - Z95 * sd, lo_b, hi_b))
    hi = model.to_params(np.clip(u_hat + Z95 * sd, lo_b, hi_b))
    return {k: (lo[k], hi[k]) for k in lo}


def _candidate(model: Model, u: np.ndarray, rss: float, n: int) -> dict[str, Any]:
    return {
        "family": model.family,
        "params": model.to_params(u),
        "n_params": model.k,
        "residual_rms": math.sqrt(rss / n),
        "aic": aic(rss, n, model.k),
    }


def fit(
    problem: str,
    data: FitData,
    profile: str | VelocityProfile = "plug",
    family: str = "cubic",
    *,
    n_boot: int = 50,
    n_grid: int = 7,
    seed: int = 0,
    progress: Callable[[float], bool | None] | None = None,
    Dr: float | str | None = None,
    n_cells: int | None = None,
) -> FitResult:
    """Fit the exact inflow solution of ``problem`` to ``data`` (or, with ``Dr``, the
    diffusive march: :mod:`segcore.fit.diffusive`).

    Parameters
    ----------
    problem : {"homogeneous", "graded"}
        Homogeneous inflow (fits the flux parameter, φ₀, S_r) or normally graded inflow
        (the flux parameter, ψ_A, S_r).
    data : FitData
        From :func:`segcore.fit.parse_csv` / :func:`segcore.fit.load_csv`.
    profile : str or VelocityProfile
        The velocity profile of the map (4.2), e.g. ``"plug"``, ``"bagnold"``, ``"linear:0.5"``.
    family : str
        A family of :data:`segcore.flux.FLUXES`, or ``"auto"``: fit each and keep the least AIC.
    n_boot : int
        Parametric-bootstrap refits, at most :data:`MAX_BOOT`; their covariance sets the axes of
        the profile-likelihood intervals ``ci95`` (fewer than 2: no intervals).
    n_grid : int
        Coarse-grid nodes per axis of the flux parameter and the inflow value (2 to :data:`MAX_GRID`).
    seed : int
        Seed of the bootstrap noise.
    progress : callable, optional
        ``progress(fraction)``; returning ``False`` raises :class:`FitCancelled`.
    Dr : None, "fit" or float
        Diffusive remixing D_r: ``None`` or 0 fits the exact D_r = 0 solution; ``"fit"``
        adds D_r ≥ 0 as a parameter, a number > 0 fits the others at that D_r (both by least
        squares on the finite-volume march, profile-likelihood intervals unless
        ``n_boot`` = 0; a single family, not ``"auto"``).
    n_cells : int, optional
        Cells of that march (16 to 2000; default 256, 96 for a family without compiled
        kernels).

    Returns
    -------
    FitResult
        A :class:`segcore.fit.diffusive.DiffusiveFitResult` when ``Dr`` is given and not 0.
    """
    t0 = time.perf_counter()
    if problem not in FIT_PROBLEMS:
        raise ValueError(f"problem must be one of {', '.join(FIT_PROBLEMS)}, got {problem!r}")
    if not isinstance(data, FitData):
        raise ValueError("data must be a FitData (use segcore.fit.parse_csv or load_csv)")
    n_boot = check_integer("n_boot", n_boot, 0, MAX_BOOT)
    n_grid = check_integer("n_grid", n_grid, 2, MAX_GRID)
    seed = check_integer("seed", seed, 0, 2**32 - 1)
    prof = parse_profile(profile)
    if Dr is not None:
        from .diffusive import fit_diffusive
        from .diffusive_model import check_dr

        Dr = check_dr(Dr)
    if Dr is not None and Dr != 0.0:
        if family == "auto":
            raise ValueError("Dr: fitting with D_r needs one family, not auto")
        check_identifiable(data, Model(problem, family, prof).k + (Dr == "fit"))  # and family
        return fit_diffusive(problem, data, prof, family, Dr, n_grid=n_grid,
                             intervals=n_boot > 0, n_cells=n_cells, progress=progress)  # fmt: skip
    families = list(FLUXES) if family == "auto" else [family]
    x_max = float(np.max(data.x))
    models = [Model(problem, f, prof, x_max=x_max) for f in families]  # validates the family
    check_identifiable(data, max(m.k for m in models))
    psi = prof.psi(data.z)
    total = sum(budget(m.k, n_grid, fine=False) for m in models)
    fine = max(budget(m.k, n_grid, n_boot=n_boot) - budget(m.k, n_grid, fine=False) for m in models)
    counter = Counter(total + fine, progress)
    fits = [(m, *fit_point(m, data.x, psi, data.phi, n_grid, counter)) for m in models]
    cands = [_candidate(m, u, rss, data.n) for m, u, rss in fits]
    best = int(np.argmin([c["aic"] for c in cands]))
    model, u0, rss0 = fits[best]
    rng = np.random.default_rng(seed)
    u_hat, rss, boot = bootstrap(model, data.x, psi, data.phi, u0, rss0, n_boot, rng, counter)
    ci: dict[str, Any] = {k: None for k in model.names}
    ci_boot = dict(ci)
    if boot.shape[0] >= 2:
        ci_boot = _interval(model, u_hat, boot)
        lo, hi = profile_intervals(
            model, data.x, psi, data.phi, u_hat, rss, np.cov(boot.T), counter
        )
        plo, phi_ = model.to_params(lo), model.to_params(hi)
        ci = {k: (plo[k], phi_[k]) for k in plo}
    cands[best] = _candidate(model, u_hat, rss, data.n)
    return FitResult(
        problem, model.family, prof, model.to_params(u_hat), ci, cands[best]["residual_rms"],
        cands[best]["aic"], data.n, n_boot, sum(m.n_solves for m in models),
        time.perf_counter() - t0, cands if family == "auto" else [], seed, x_max, ci_boot,
    )  # fmt: skip


def fit_homogeneous(data: FitData, profile: str | VelocityProfile = "plug", family: str = "cubic",
                    **kw: Any) -> FitResult:  # fmt: skip
    """:func:`fit` of the homogeneous inflow (part 2 §5): flux parameter, φ₀, S_r."""
    return fit("homogeneous", data, profile, family, **kw)


def fit_graded(data: FitData, profile: str | VelocityProfile = "plug", family: str = "cubic",
               **kw: Any) -> FitResult:  # fmt: skip
    """:func:`fit` of the normally graded inflow (part 2 §6): flux parameter, ψ_A, S_r."""
    return fit("graded", data, profile, family, **kw)
