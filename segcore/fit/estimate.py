"""Least squares on the exact solutions by nested lattices; the parametric bootstrap.

The fitted field φ(x, z; θ) of Gajjar (2016, thesis, part 2 §5–6) has shocks, so the residual
sum of squares (RSS) is piecewise smooth in θ with jumps wherever a shock crosses a
measurement; derivative-based local solvers stall on those jumps.  The scheme (justified in
``docs/fit.md``) uses RSS values only:

1. a coarse lattice over the flux parameter and the inflow value (one exact solve per node),
   each node scanned over a log lattice of S_r at almost no cost
   (φ(ξ, ψ; S_r) = φ(S_r ξ, ψ; 1), see :mod:`segcore.fit.model`);
2. from the best :data:`N_CHAINS` distinct coarse nodes, a pattern search on 3 × 3
   (× :data:`ZOOM_SR`) lattices: move to the best node, halve the step when the centre is
   best, at most :data:`ZOOM_ITER` lattices;
3. a fine lattice of ± :data:`BOOT_HALF` standard errors (from a finite-difference Jacobian
   with steps of :data:`DIFF_STEP`, wider than the jumps) on which the data and every
   parametric-bootstrap replicate are refitted: the RSS of all replicates on the whole lattice
   is one matrix product, and the minimum is refined by a parabola through its neighbours;
4. profile-likelihood 95 % intervals (:func:`segcore.fit.profile.profile_intervals`) on lattices along the
   conditional axes of the bootstrap covariance: the RSS seen along one parameter is a smooth
   slope ending at a wall where a shock crosses a measurement, the estimate often sits at the
   wall, and the bootstrap refits from there fall on one side only (``docs/fit.md``).

Every stage has a declared largest number of exact solves (:func:`budget`), fixed before it
starts.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import optimize, special

from .._typing import FloatArray
from .model import Model

__all__ = [
    "FitCancelled",
    "Counter",
    "Lattice",
    "budget",
    "coarse",
    "zoom",
    "standard_errors",
    "fine_lattice",
    "lattice_fit",
    "fit_point",
    "DIFF_STEP",
    "N_SR_GRID",
    "N_CHAINS",
    "ZOOM_ITER",
    "ZOOM_SR",
    "BOOT_NODES",
    "BOOT_SR",
    "BOOT_HALF",
    "MAX_WIDEN",
    "N_WHITEN",
    "WHITE_HALF",
    "whitened_lattice",
    "bootstrap",
    "noise_level",
]


#: Finite-difference step of the Jacobian (internal coordinates: flux parameter, inflow
#: value, log10 S_r); 0.02 moves a shock by a few data spacings, averaging over the jumps.
DIFF_STEP = 0.02
#: S_r values of the coarse lattice (log-spaced over the fitted range).
N_SR_GRID = 25
#: Distinct coarse nodes refined by zooming.
N_CHAINS = 2
#: Most pattern-search lattices per chain (each 3**(k-1) solves, fewer with cache hits).
ZOOM_ITER = 14
#: Step ratio of the pattern search when the centre is best.
ZOOM_SHRINK = 0.5
#: S_r values of a zoom lattice.
ZOOM_SR = 9
#: Nodes per solved axis of the fine (bootstrap) lattice.
BOOT_NODES = 9
#: S_r values of the fine lattice.
BOOT_SR = 41
#: Half-width of the fine lattice, in standard errors.
BOOT_HALF = 4.5
#: Least half-width of the fine lattice in log10 S_r (S_r costs no solves: keep it wide).
SR_MIN_HALF = 0.1
#: Times the fine lattice is widened when bootstrap refits pile up on its edge.
MAX_WIDEN = 3
#: Widening factor of a coordinate whose refits pile up on the edge.
WIDEN = 2.5
#: Largest fraction of refits allowed on the fine lattice's edge before it is widened.
EDGE_FRACTION = 0.02
#: Lattices along the principal axes of the bootstrap covariance after the pilot.
N_WHITEN = 2
#: Half-width of those lattices, in standard deviations of the previous refits.
WHITE_HALF = 4.5
#: Their S_r axis spans this many times more (conditional standard deviations: narrow).
WHITE_SR_SPAN = 3.0
#: S_r values of those lattices.
WHITE_SR = 121


class FitCancelled(Exception):
    """Raised when the progress callback returns ``False`` (the run is stale)."""


@dataclass
class Counter:
    """Counts lattice nodes (exact solves) and reports progress against a fixed budget."""

    total: int
    progress: Callable[[float], bool | None] | None = None
    done: int = 0

    def tick(self, n: int = 1) -> None:
        self.done += n
        if self.progress is not None and self.progress(min(self.done / self.total, 1.0)) is False:
            raise FitCancelled()


def budget(k: int, n_grid: int, fine: bool = True, n_boot: int = 1000) -> int:
    """Most exact solves of one fit with ``k`` parameters (``fine``: with the fine lattices and
    ``n_boot`` bootstrap refits).

    Coarse ``n_grid**(k-1)``; pattern search :data:`N_CHAINS` × :data:`ZOOM_ITER` × 3**(k-1);
    Jacobian k − 1; fine lattice :data:`BOOT_NODES`**(k-1), built at most
    1 + :data:`MAX_WIDEN` + :data:`N_WHITEN` times;
    one check per refit on the last whitened lattice; with ``n_boot`` ≥ 2 the profile
    intervals (:func:`segcore.fit.profile.profile_budget`).
    """
    from .profile import profile_budget  # the profiles build on this module's lattices

    s = k - 1
    n = n_grid**s + N_CHAINS * ZOOM_ITER * 3**s
    fine_n = s + (1 + MAX_WIDEN + N_WHITEN) * BOOT_NODES**s + n_boot
    fine_n += profile_budget(k) if n_boot >= 2 else 0
    return n + (fine_n if fine else 0)


@dataclass
class Lattice:
    """A tensor lattice: axes of the solved coordinates and of log10 S_r, and φ on it."""

    axes: list[FloatArray]
    pred: FloatArray  # (nodes, n_sr, n_data)
    #: Affine map u = origin + basis @ w from lattice coordinates w (``None``: w is u).
    origin: FloatArray | None = None
    basis: FloatArray | None = None

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.size for a in self.axes)

    def rss(self, y: FloatArray) -> FloatArray:
        """RSS of data ``y`` (n,) or replicates (m, n) at every node: shape ``(m, *shape)``."""
        ys = np.atleast_2d(y)
        p = self.pred.reshape(-1, self.pred.shape[-1])
        r = (p * p).sum(axis=1)[:, None] - 2.0 * (p @ ys.T) + (ys * ys).sum(axis=1)[None, :]
        return np.maximum(r.T, 0.0).reshape(ys.shape[0], *self.shape)

    def best(self, rss: FloatArray) -> FloatArray:
        """The lattice minimum of one RSS array, refined by a parabola along each axis."""
        idx = np.unravel_index(int(np.argmin(rss)), rss.shape)
        u = np.empty(len(self.axes))
        for d, ax in enumerate(self.axes):
            i = int(idx[d])
            u[d] = ax[i]
            if 0 < i < ax.size - 1:
                lo: list[int | np.intp] = list(idx)
                hi: list[int | np.intp] = list(idx)
                lo[d], hi[d] = i - 1, i + 1
                fm, f0, fp = rss[tuple(lo)], rss[idx], rss[tuple(hi)]
                den = fm - 2.0 * f0 + fp
                if den > 0:
                    u[d] += 0.5 * (ax[i + 1] - ax[i]) * float(np.clip((fm - fp) / den, -1, 1))
        return u

    def to_u(self, w: FloatArray) -> FloatArray:
        """Internal coordinates of lattice coordinates ``w`` (k,) or (m, k)."""
        if self.basis is None or self.origin is None:
            return w
        return self.origin + w @ self.basis.T


def _build(
    model: Model, x: FloatArray, psi: FloatArray, axes: list[FloatArray], counter: Counter
) -> Lattice:
    lo, hi = model.bounds()
    solved = [np.clip(a, lo[i], hi[i]) for i, a in enumerate(axes[:-1])]
    sr = np.clip(axes[-1], lo[-1], hi[-1])
    axes = [*solved, sr]
    nodes = np.stack(np.meshgrid(*solved, indexing="ij"), axis=-1).reshape(-1, len(solved))
    pred = np.empty((nodes.shape[0], sr.size, x.size))
    for j, node in enumerate(nodes):
        pred[j] = model.predict_node(node, sr, x, psi)
        counter.tick()
    return Lattice(axes, pred)


def coarse(
    model: Model, x: FloatArray, psi: FloatArray, y: FloatArray, n_grid: int, counter: Counter
) -> list[tuple[float, FloatArray, FloatArray]]:
    """Coarse lattice; the :data:`N_CHAINS` best distinct nodes as (RSS, u, spacing)."""
    lo, hi = model.bounds()
    s = model.k - 1
    axes = [lo[i] + (hi[i] - lo[i]) * (np.arange(n_grid) + 0.5) / n_grid for i in range(s)]
    axes.append(np.linspace(lo[-1], hi[-1], N_SR_GRID))
    lat = _build(model, x, psi, axes, counter)
    r = lat.rss(y)[0]
    per_node = r.reshape(-1, N_SR_GRID)
    order = np.argsort(per_node.min(axis=1))[:N_CHAINS]
    step = np.append((hi[:s] - lo[:s]) / n_grid, (hi[-1] - lo[-1]) / (N_SR_GRID - 1))
    out = []
    for j in order:
        idx = np.unravel_index(int(j) * N_SR_GRID + int(np.argmin(per_node[j])), r.shape)
        u = np.array([axes[d][idx[d]] for d in range(model.k)])
        out.append((float(per_node[j].min()), u, step.copy()))
    return out


def zoom(
    model: Model,
    x: FloatArray,
    psi: FloatArray,
    y: FloatArray,
    u: FloatArray,
    step: FloatArray,
    counter: Counter,
) -> tuple[float, FloatArray]:
    """Pattern search on 3 × 3 (× :data:`ZOOM_SR`) lattices, at most :data:`ZOOM_ITER` of them.

    Each lattice spans ± ``step`` around ``u``: if its best node is off-centre the search
    moves there with the same step, otherwise the step is halved (revisited nodes are
    cached solves).  Returns (RSS, u) of the last lattice's parabola-refined minimum, or of
    its best node when the refined point is no better.
    """
    s = model.k - 1
    lat, r = None, np.zeros(1)
    for _ in range(ZOOM_ITER):
        axes = [u[d] + step[d] * np.linspace(-1, 1, 3) for d in range(s)]
        axes.append(u[-1] + 2 * step[-1] * np.linspace(-1, 1, ZOOM_SR))
        lat = _build(model, x, psi, axes, counter)
        r = lat.rss(y)[0]
        idx = np.unravel_index(int(np.argmin(r)), r.shape)
        centre = all(idx[d] == 1 or lat.axes[d][idx[d]] == u[d] for d in range(s))
        u = np.array([lat.axes[d][idx[d]] for d in range(model.k)])
        if centre:
            step = ZOOM_SHRINK * step
    assert lat is not None
    ref = lat.best(r)
    res = model.predict_u(ref, x, psi) - y
    if float(res @ res) <= float(np.min(r)):
        return float(res @ res), ref
    return float(np.min(r)), u


def standard_errors(
    model: Model, x: FloatArray, psi: FloatArray, y: FloatArray, u: FloatArray, counter: Counter
) -> tuple[FloatArray, float]:
    """Approximate standard errors of u (σ²(JᵀJ)⁻¹, steps :data:`DIFF_STEP`) and σ."""
    lo, hi = model.bounds()
    r0 = model.predict_u(u, x, psi) - y
    sigma = float(np.sqrt((r0 @ r0) / max(x.size - model.k, 1)))
    jac = np.empty((x.size, model.k))
    for d in range(model.k):
        h = DIFF_STEP
        up = u.copy()
        up[d] = u[d] + h if u[d] + h <= hi[d] else u[d] - h
        jac[:, d] = (model.predict_u(up, x, psi) - y - r0) / (up[d] - u[d])
        counter.tick(int(d < model.k - 1))
    width = hi - lo
    try:
        cov = np.linalg.pinv(jac.T @ jac) * sigma**2
        se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    except np.linalg.LinAlgError:  # pragma: no cover - pinv of a finite matrix
        se = 0.1 * width
    return np.clip(se, 2e-4 * width, 0.1 * width), sigma


def fine_lattice(
    model: Model, x: FloatArray, psi: FloatArray, u: FloatArray, half: FloatArray, counter: Counter
) -> Lattice:
    """The fine lattice: ``u`` ± ``half`` (per coordinate)."""
    axes = [u[d] + half[d] * np.linspace(-1, 1, BOOT_NODES) for d in range(model.k - 1)]
    axes.append(u[-1] + half[-1] * np.linspace(-1, 1, BOOT_SR))
    return _build(model, x, psi, axes, counter)


def whitened_lattice(
    model: Model,
    x: FloatArray,
    psi: FloatArray,
    u: FloatArray,
    cov: FloatArray,
    half: float,
    counter: Counter,
) -> Lattice:
    """A lattice on the principal axes of ``cov``: u = ``u`` + L w, w ∈ [−half, half]^k.

    L is the Cholesky factor of ``cov`` (LLᵀ = cov) with log10 S_r last, so the solved
    coordinates depend only on the first k − 1 entries of w: each solved node carries its
    own line of S_r values (free, by the S_r scaling).  On these axes the RSS of a
    replicate is near-isotropic, so the lattice minimum refined along each axis by a
    parabola resolves a narrow, oblique valley that an axis-aligned lattice quantizes.
    """
    lo, hi = model.bounds()
    s = model.k - 1
    floor = (1e-4 * (hi - lo)) ** 2
    L = np.linalg.cholesky(0.5 * (cov + cov.T) + np.diag(floor))
    w_s = [half * np.linspace(-1, 1, BOOT_NODES) for _ in range(s)]
    w_sr = WHITE_SR_SPAN * half * np.linspace(-1, 1, WHITE_SR)
    nodes = np.stack(np.meshgrid(*w_s, indexing="ij"), axis=-1).reshape(-1, s)
    pred = np.empty((nodes.shape[0], w_sr.size, x.size))
    for j, wn in enumerate(nodes):
        us = np.clip(u[:s] + L[:s, :s] @ wn, lo[:s], hi[:s])
        log_sr = u[-1] + L[-1, :s] @ wn + L[-1, -1] * w_sr
        pred[j] = model.predict_node(us, np.clip(log_sr, lo[-1], hi[-1]), x, psi)
        counter.tick()
    return Lattice([*w_s, w_sr], pred, origin=u.copy(), basis=L)


def lattice_fit(lat: Lattice, y: FloatArray) -> FloatArray:
    """Refits of data or replicates (m, n) on a lattice: (m, k) internal coordinates."""
    r = lat.rss(y)
    return lat.to_u(np.array([lat.best(ri) for ri in r]))


def fit_point(
    model: Model, x: FloatArray, psi: FloatArray, y: FloatArray, n_grid: int, counter: Counter
) -> tuple[FloatArray, float]:
    """The least-squares estimate of the coarse lattice and zoom stages: (u, RSS)."""
    starts = coarse(model, x, psi, y, n_grid, counter)
    chains = [zoom(model, x, psi, y, u, st, counter) for _, u, st in starts]
    rss, u = min(chains, key=lambda t: t[0])
    return u, rss


def _on_edge(model: Model, lat: Lattice, u: FloatArray) -> FloatArray:
    """Per coordinate, the fraction of refits on a lattice edge that is not a parameter bound."""
    lo, hi = model.bounds()
    out = np.zeros(len(lat.axes))
    for d, ax in enumerate(lat.axes):
        a, b = float(ax[0]), float(ax[-1])
        out[d] = np.mean(((u[:, d] <= a) & (a > lo[d])) | ((u[:, d] >= b) & (b < hi[d])))
    return out


def noise_level(y_hat: FloatArray, y: FloatArray, k: int) -> float:
    """σ of measurements clipped to [0, 1] (a censored normal), for a fit with ``k`` parameters.

    Maximum likelihood over σ with the fitted field ``y_hat`` fixed: a value strictly inside
    (0, 1) has the normal density, a value of exactly 0 (or 1) the probability
    Φ(−ŷ/σ) (or Φ((ŷ − 1)/σ)) that the noise pushed it out of range; the result is scaled by
    √(n/(n − k)) for the fitted parameters.
    """
    inner = (y > 0.0) & (y < 1.0)
    r2 = float(((y - y_hat)[inner] ** 2).sum())
    lo0, hi1 = -y_hat[y <= 0.0], y_hat[y >= 1.0] - 1.0
    n_in = int(inner.sum())

    def nll(log_s: float) -> float:
        sg = math.exp(log_s)
        out = n_in * log_s + 0.5 * r2 / sg**2
        out -= float(special.log_ndtr(lo0 / sg).sum() + special.log_ndtr(hi1 / sg).sum())
        return out

    res = optimize.minimize_scalar(nll, bounds=(math.log(1e-6), 0.0), method="bounded")
    return math.exp(float(res.x)) * math.sqrt(y.size / max(y.size - k, 1))


def _pilot(
    model: Model,
    x: FloatArray,
    psi: FloatArray,
    y: FloatArray,
    u0: FloatArray,
    rss0: float,
    ys: FloatArray | None,
    counter: Counter,
) -> tuple[FloatArray, float, FloatArray, Lattice]:
    """The pilot: axis-aligned lattices ± :data:`BOOT_HALF` standard errors, widened where
    the refits of the replicates ``ys`` pile up on an edge.  Returns (û, RSS, refits, lattice).
    """
    se, _ = standard_errors(model, x, psi, y, u0, counter)
    half = BOOT_HALF * se
    half[-1] = max(half[-1], SR_MIN_HALF)
    u_hat, rss, boot = u0, rss0, np.empty((0, model.k))
    for _ in range(1 + MAX_WIDEN):
        lat = fine_lattice(model, x, psi, u0, half, counter)
        u_hat, rss = _better(model, x, psi, y, lat, u_hat, rss)
        if ys is None:
            break
        boot = lattice_fit(lat, ys)
        edge = _on_edge(model, lat, boot) > EDGE_FRACTION
        if not edge.any():
            break
        half = np.where(edge, WIDEN * half, half)
    return u_hat, rss, boot, lat


def _better(
    model: Model,
    x: FloatArray,
    psi: FloatArray,
    y: FloatArray,
    lat: Lattice,
    u: FloatArray,
    rss: float,
) -> tuple[FloatArray, float]:
    """The refit of the data on ``lat`` if its RSS is no larger than ``rss``, else (u, rss)."""
    lo, hi = model.bounds()
    u1 = np.clip(lattice_fit(lat, y)[0], lo, hi)
    r1 = model.predict_u(u1, x, psi) - y
    return (u1, float(r1 @ r1)) if float(r1 @ r1) <= rss else (u, rss)


def _checked_refits(
    model: Model,
    x: FloatArray,
    psi: FloatArray,
    lat: Lattice,
    ys: FloatArray,
    counter: Counter,
    check: bool = True,
) -> tuple[FloatArray, FloatArray]:
    """Refits of ``ys`` on ``lat``: the parabola-refined minimum where its exact RSS is no
    larger than the best node's, else the best node (a refinement across a shock can land
    where a measurement changes side).  Returns (u (m, k), w (m, k)); one solve per replicate
    (``check=False``: the refined minimum unchecked, no solves).
    """
    lo, hi = model.bounds()
    r = lat.rss(ys)
    out, ws = np.empty((ys.shape[0], model.k)), np.empty((ys.shape[0], model.k))
    for b, rb in enumerate(r):
        idx = np.unravel_index(int(np.argmin(rb)), rb.shape)
        w_node = np.array([ax[i] for ax, i in zip(lat.axes, idx, strict=True)])
        w_ref = lat.best(rb)
        u_ref = np.clip(lat.to_u(w_ref), lo, hi)
        better = True
        if check:
            res = model.predict_u(u_ref, x, psi) - ys[b]
            counter.tick()
            better = float(res @ res) <= float(rb[idx])
        ws[b] = w_ref if better else w_node
        out[b] = u_ref if better else np.clip(lat.to_u(w_node), lo, hi)
    return out, ws


def bootstrap(
    model: Model,
    x: FloatArray,
    psi: FloatArray,
    y: FloatArray,
    u0: FloatArray,
    rss0: float,
    n_boot: int,
    rng: np.random.Generator,
    counter: Counter,
) -> tuple[FloatArray, float, FloatArray]:
    """Estimate on the fine lattices and ``n_boot`` parametric-bootstrap refits on them.

    Each replicate is the fitted field plus Gaussian noise of the fitted level σ
    (:func:`noise_level`), clipped to [0, 1] like a measured concentration.  The replicates
    are refitted on the pilot lattice (:func:`_pilot`), then :data:`N_WHITEN` times on a
    lattice along the principal axes of the previous refits' covariance
    (:func:`whitened_lattice`), half-width :data:`WHITE_HALF` sd, widened by :data:`WIDEN`
    when refits pile up on its edge.  Returns (û, RSS(û), refits (n_boot, k)).
    """
    lo, hi = model.bounds()
    ys = None
    if n_boot >= 2:
        y_hat = model.predict_u(u0, x, psi)
        sigma = noise_level(y_hat, y, model.k)
        ys = np.clip(y_hat + sigma * rng.standard_normal((n_boot, x.size)), 0.0, 1.0)
    u_hat, rss, boot, _ = _pilot(model, x, psi, y, u0, rss0, ys, counter)
    if ys is None:
        return u_hat, rss, boot
    half = WHITE_HALF
    for i in range(N_WHITEN):
        lat = whitened_lattice(model, x, psi, u0, np.cov(boot.T), half, counter)
        boot, w = _checked_refits(model, x, psi, lat, ys, counter, check=i == N_WHITEN - 1)
        u_hat, rss = _better(model, x, psi, y, lat, u_hat, rss)
        edge = np.abs(w) >= np.array([ax[-1] for ax in lat.axes])
        if np.mean(edge.any(axis=1)) > EDGE_FRACTION:
            half *= WIDEN
    return u_hat, rss, boot
