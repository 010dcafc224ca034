"""Profile-likelihood 95 % intervals of the fitted parameters (Gajjar 2016, thesis, part 2 §5–6).

The RSS of the exact field φ(x, z; θ) seen along one parameter is a smooth slope ending at a
wall wherever a shock crosses a measurement; the estimate often sits at such a wall, and the
parametric-bootstrap refits of :mod:`segcore.fit.estimate` from there fall on one side only,
so a symmetric interval about the estimate under-covers (``docs/fit.md``).  The interval of
each parameter is instead the set where its profile RSS stays within the F threshold of the
least RSS (:func:`profile_intervals`), the profile being minimised over the other
parameters on lattices along the conditional axes of the bootstrap covariance
(:func:`profile_rss`).  Its largest number of exact solves is :func:`profile_budget`.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

from .estimate import Counter, FloatArray, noise_level
from .model import Model

__all__ = ["LEVEL", "profile_budget", "profile_rss", "profile_intervals"]

#: Slices of a profiled parameter, spanning ± :data:`PROF_HALF` bootstrap standard deviations.
PROF_SLICES = 11
#: Half-width of the profiled range, in bootstrap standard deviations.
PROF_HALF = 5.0
#: Nodes per other solved axis when a solved parameter is profiled (± :data:`PROF_INNER`).
PROF_NODES = 9
#: Their half-width, in conditional standard deviations.
PROF_INNER = 4.0
#: S_r values on each node's line when a solved parameter is profiled.
PROF_SR = 33
#: Nodes per solved axis of each slice when S_r is profiled (± :data:`PROF_INNER_SR`).
PROF_NODES_SR = 5
#: Their half-width, in conditional standard deviations.
PROF_INNER_SR = 2.0
#: Profiled values of log10 S_r (S_r costs no solves).
PROF_T = 81
#: Most times a profile is rebuilt twice as wide when its interval reaches the edge.
PROF_WIDEN = 2
#: Coverage of the intervals.
LEVEL = 0.95


def profile_budget(k: int) -> int:
    """Most exact solves of the profile intervals of ``k`` parameters (:func:`profile_intervals`)."""
    s = k - 1
    per = (s * PROF_NODES ** max(s - 1, 0) + PROF_NODES_SR**s) * PROF_SLICES
    return (1 + PROF_WIDEN) * per


def _profile_axes(cov: FloatArray, j: int, floor: FloatArray) -> FloatArray:
    """M with u = û + M w: the Cholesky factor of ``cov`` with coordinate ``j`` first and, if
    ``j`` is solved, log10 S_r last (rows back in the order of u).  Then w₁ moves u_j alone
    (u_j = û_j + M[j, 0] w₁) and the other w are the conditional principal axes."""
    k = cov.shape[0]
    order = [j, *[d for d in range(k - 1) if d != j]] + ([k - 1] if j < k - 1 else [])
    c = 0.5 * (cov + cov.T) + np.diag(floor)
    L = np.linalg.cholesky(c[np.ix_(order, order)])
    M = np.empty_like(L)
    M[order] = L
    return M


def profile_rss(
    model: Model,
    x: FloatArray,
    psi: FloatArray,
    y: FloatArray,
    u_hat: FloatArray,
    cov: FloatArray,
    j: int,
    half: float,
    counter: Counter,
) -> tuple[FloatArray, FloatArray]:
    """The profile RSS of coordinate ``j``: min over the other coordinates, on lattices.

    Returns (values of u_j, profile RSS).  A solved ``j``: :data:`PROF_SLICES` values of w₁
    in [−``half``, ``half``], each with :data:`PROF_NODES` nodes per other solved axis and a
    line of :data:`PROF_SR` values of log10 S_r (conditional axes of ``cov``, :func:`_profile_axes`).
    ``j`` = log10 S_r: :data:`PROF_T` values over the same span, free by the S_r scaling;
    the other coordinates on :data:`PROF_NODES_SR` nodes per axis around each of
    :data:`PROF_SLICES` points of their regression on S_r.
    """
    lo, hi = model.bounds()
    s = model.k - 1
    M = _profile_axes(cov, j, (1e-4 * (hi - lo)) ** 2)
    w1 = half * np.linspace(-1, 1, PROF_SLICES)
    sr_prof = j == s
    n_in, h_in = (PROF_NODES_SR, PROF_INNER_SR) if sr_prof else (PROF_NODES, PROF_INNER)
    inner = [h_in * np.linspace(-1, 1, n_in)] * (s if sr_prof else s - 1)
    w = np.stack(np.meshgrid(w1, *inner, indexing="ij"), axis=-1).reshape(-1, 1 + len(inner))
    if sr_prof:
        t = u_hat[s] + M[s, 0] * half * np.linspace(-1, 1, PROF_T)
    else:
        t = u_hat[j] + M[j, 0] * w1
        w_sr = PROF_INNER * np.linspace(-1, 1, PROF_SR)
    prof = np.full(t.size, np.inf)
    for wn in w:
        us = np.clip(u_hat[:s] + M[:s, : wn.size] @ wn, lo[:s], hi[:s])
        if sr_prof:
            log_sr = t
        else:
            log_sr = u_hat[s] + M[s, :s] @ wn + M[s, s] * w_sr
        pred = model.predict_node(us, np.clip(log_sr, lo[s], hi[s]), x, psi)
        counter.tick()
        rss = ((pred - y) ** 2).sum(axis=1)
        if sr_prof:
            prof = np.minimum(prof, rss)
        else:
            i = int(np.argmin(np.abs(w1 - wn[0])))
            prof[i] = min(prof[i], float(np.min(rss)))
    return np.clip(t, lo[j], hi[j]), prof


def _crossings(
    t: FloatArray, excess: FloatArray, thr: float, i_hat: int
) -> tuple[float, float, bool]:
    """The outermost values of ``t`` whose profile excess is within ``thr`` (including the
    estimate's index ``i_hat``), interpolated linearly in √excess to the crossing; and whether
    that hull reaches an end of ``t``."""
    inside = np.flatnonzero(excess <= thr)
    a = min(int(np.min(inside)), i_hat) if inside.size else i_hat
    b = max(int(np.max(inside)), i_hat) if inside.size else i_hat
    r, e = math.sqrt(thr), np.sqrt(np.maximum(excess, 0.0))

    def cross(i_in: int, i_out: int) -> float:
        f = (r - e[i_in]) / (e[i_out] - e[i_in]) if e[i_out] > e[i_in] else 0.0
        return float(t[i_in] + float(np.clip(f, 0.0, 1.0)) * (t[i_out] - t[i_in]))

    lo = float(t[0]) if a == 0 else cross(a, a - 1)
    hi = float(t[-1]) if b == t.size - 1 else cross(b, b + 1)
    return lo, hi, a == 0 or b == t.size - 1


def profile_intervals(
    model: Model,
    x: FloatArray,
    psi: FloatArray,
    y: FloatArray,
    u_hat: FloatArray,
    rss_hat: float,
    cov: FloatArray,
    counter: Counter,
) -> tuple[FloatArray, FloatArray]:
    """Profile-likelihood 95 % intervals of every coordinate (internal coordinates).

    The interval of u_j is {t : P_j(t) − RSS_min ≤ σ̂² F₀.₉₅(1, n − k)} (the F form of the
    likelihood-ratio interval of nonlinear least squares with an estimated variance, Bates &
    Watts 1988, §6.1), P_j the profile RSS (:func:`profile_rss`, on axes from the bootstrap
    covariance ``cov``), RSS_min the least RSS seen, σ̂ the censored-normal noise level
    (:func:`noise_level`).  The hull of the accepted values is taken (a profile with jumps
    can dip back under the threshold); a profile whose hull reaches its edge is rebuilt twice
    as wide, at most :data:`PROF_WIDEN` times, and the interval is cut at the bounds.
    """
    lo_b, hi_b = model.bounds()
    n, k = x.size, model.k
    sigma = noise_level(model.predict_u(u_hat, x, psi), y, k)
    thr = sigma**2 * float(stats.f.ppf(LEVEL, 1, max(n - k, 1)))
    lo, hi = u_hat.copy(), u_hat.copy()
    for j in range(k):
        half = PROF_HALF
        for attempt in range(1 + PROF_WIDEN):
            t, prof = profile_rss(model, x, psi, y, u_hat, cov, j, half, counter)
            excess = prof - min(rss_hat, float(np.min(prof)))
            i_hat = int(np.argmin(np.abs(t - u_hat[j])))
            a, b, edge = _crossings(t, excess, thr, i_hat)
            at_bound = (a <= lo_b[j]) or (b >= hi_b[j])
            if not edge or at_bound or attempt == PROF_WIDEN:
                break
            half *= 2.0
        lo[j], hi[j] = min(a, u_hat[j]), max(b, u_hat[j])
    return np.clip(lo, lo_b, hi_b), np.clip(hi, lo_b, hi_b)
