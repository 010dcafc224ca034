"""Least squares on the exact solutions, with a coarse-grid start and bootstrap intervals.

The fitted field φ(x, z; θ) of Gajjar (2016, thesis, part 2 §5–6) has shocks, so the residual
is piecewise smooth in θ with small jumps wherever a shock crosses a measurement.  The scheme
(justified in ``docs/fit.md``):

1. a coarse grid over the flux parameter and the inflow value (one exact solve per node),
   each node scanned over a log grid of S_r for free (φ(ξ, ψ; S_r) = φ(S_r ξ, ψ; 1));
2. bounded trust-region least squares (``scipy.optimize.least_squares``, ``trf``) from the
   best few distinct grid nodes, with forward differences of step :data:`DIFF_STEP` in the
   internal coordinates: far larger than the rounding level, so the Jacobian sees the
   average slope across the jumps rather than one jump;
3. a parametric bootstrap with a number of refits fixed before it starts.

Every stage has a declared worst-case number of model evaluations (:func:`budget`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import optimize

from .model import Model

__all__ = [
    "FitCancelled",
    "Counter",
    "budget",
    "grid_starts",
    "refine",
    "fit_point",
    "bootstrap",
    "DIFF_STEP",
    "N_SR_GRID",
    "N_STARTS",
    "MAX_NFEV",
    "MAX_NFEV_BOOT",
]

FloatArray = NDArray[np.float64]

#: Forward-difference step of the Jacobian in the internal coordinates (γ, φ₀ or ψ_A,
#: log10 S_r): 0.02 moves a shock by ~0.01–0.05 in ψ, a few data spacings.
DIFF_STEP = 0.02
#: S_r values scanned per grid node (log-spaced over the fitted range).
N_SR_GRID = 25
#: Distinct grid nodes refined by least squares.
N_STARTS = 3
#: Most residual evaluations of one least-squares refinement (each also costs k Jacobian
#: evaluations).
MAX_NFEV = 30
#: Most residual evaluations of one bootstrap refit.
MAX_NFEV_BOOT = 15


class FitCancelled(Exception):
    """Raised when the progress callback returns ``False`` (the run is stale)."""


@dataclass
class Counter:
    """Counts model evaluations and reports progress against a fixed budget."""

    total: int
    progress: Callable[[float], bool | None] | None = None
    done: int = 0

    def tick(self, n: int = 1) -> None:
        self.done += n
        if self.progress is not None and self.progress(min(self.done / self.total, 1.0)) is False:
            raise FitCancelled()


def budget(k: int, n_grid: int, n_boot: int) -> int:
    """Worst-case model evaluations of one fit with ``n_boot`` bootstrap refits.

    Grid: ``n_grid**(k-1)`` nodes × :data:`N_SR_GRID` S_r values; refinement:
    :data:`N_STARTS` × :data:`MAX_NFEV` × (k + 1); bootstrap: ``n_boot`` ×
    :data:`MAX_NFEV_BOOT` × (k + 1).
    """
    grid = n_grid ** (k - 1) * N_SR_GRID
    return grid + (N_STARTS * MAX_NFEV + n_boot * MAX_NFEV_BOOT) * (k + 1)


def _axes(model: Model, n_grid: int) -> list[FloatArray]:
    lo, hi = model.bounds()
    axes = [
        lo[i] + (hi[i] - lo[i]) * (np.arange(n_grid) + 0.5) / n_grid for i in range(model.k - 1)
    ]
    axes.append(np.linspace(lo[-1], hi[-1], N_SR_GRID))
    return axes


def grid_starts(
    model: Model, x: FloatArray, psi: FloatArray, y: FloatArray, n_grid: int, counter: Counter
) -> list[FloatArray]:
    """The :data:`N_STARTS` best grid points, at most one per (flux parameter, inflow) node."""
    axes = _axes(model, n_grid)
    nodes = np.stack(np.meshgrid(*axes[:-1], indexing="ij"), axis=-1).reshape(-1, model.k - 1)
    best: list[tuple[float, FloatArray]] = []
    for node in nodes:
        rss = np.empty(N_SR_GRID)
        for j, ls in enumerate(axes[-1]):
            r = model.predict_u(np.append(node, ls), x, psi) - y
            rss[j] = float(r @ r)
        counter.tick(N_SR_GRID)
        j = int(np.argmin(rss))
        best.append((float(rss[j]), np.append(node, axes[-1][j])))
    best.sort(key=lambda t: t[0])
    return [u for _, u in best[:N_STARTS]]


def refine(
    model: Model,
    x: FloatArray,
    psi: FloatArray,
    y: FloatArray,
    u0: FloatArray,
    counter: Counter,
    max_nfev: int = MAX_NFEV,
) -> tuple[FloatArray, float]:
    """Bounded least squares from ``u0``; returns (u, RSS)."""
    lo, hi = model.bounds()

    def resid(u: FloatArray) -> FloatArray:
        counter.tick()
        return model.predict_u(u, x, psi) - y

    u0 = np.clip(u0, lo, hi)
    f0 = resid(u0)
    res = optimize.least_squares(
        resid, u0, bounds=(lo, hi), method="trf", diff_step=DIFF_STEP, max_nfev=max_nfev,
        x_scale=np.maximum(hi - lo, 1e-12) * 0.1,
    )  # fmt: skip
    rss = float(res.fun @ res.fun)
    if rss > float(f0 @ f0):  # never worse than the start
        return u0, float(f0 @ f0)
    return np.asarray(res.x, dtype=float), rss


def fit_point(
    model: Model, x: FloatArray, psi: FloatArray, y: FloatArray, n_grid: int, counter: Counter
) -> tuple[FloatArray, float]:
    """The least-squares estimate: grid start, then the best of the refinements."""
    out = [
        refine(model, x, psi, y, u0, counter)
        for u0 in grid_starts(model, x, psi, y, n_grid, counter)
    ]
    return min(out, key=lambda t: t[1])


def bootstrap(
    model: Model,
    x: FloatArray,
    psi: FloatArray,
    u_hat: FloatArray,
    sigma: float,
    n_boot: int,
    rng: np.random.Generator,
    counter: Counter,
) -> FloatArray:
    """``n_boot`` parametric-bootstrap refits, shape (n_boot, k), in internal coordinates.

    Each replicate is the fitted field plus Gaussian noise of the fitted level, clipped to
    [0, 1] like a measured concentration, refitted from ``u_hat``.
    """
    y_hat = model.predict_u(u_hat, x, psi)
    out = np.empty((n_boot, model.k))
    for b in range(n_boot):
        y_b = np.clip(y_hat + sigma * rng.standard_normal(y_hat.size), 0.0, 1.0)
        out[b] = refine(model, x, psi, y_b, u_hat, counter, MAX_NFEV_BOOT)[0]
    return out
