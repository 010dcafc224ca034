"""Compiled (numba) kernels of the finite-volume schemes, parts 2–4 of the reference.

The same discretisations as the numpy operators of :mod:`segcore.numerics.muscl`,
:mod:`segcore.numerics.diffusion` and :mod:`segcore.numerics.solver2d`, written as loops
over cells for ``numba.njit(cache=True)``:

- the exact Godunov flux of f = −S_r F for the cubic F = A φ(1 − φ)(1 − γφ) (part 2 (3.4),
  the quadratic (2.14) at γ = 0) in the factored form that makes F(0) = F(1) = 0 exactly;
- MUSCL slopes with the minmod, van Leer, MC and superbee limiters (ghost states 1 below,
  0 above), MUSCL–Hancock, and SSP-RK(1|2|3) with Kahan-compensated updates;
- implicit diffusion D_r φ_zz with no-flux walls by the Thomas algorithm (a tridiagonal
  solve per stage; the matrix is an M-matrix with unit column sums of (I − Δt D)).

A kernel call takes up to ``max_steps`` CFL-adaptive steps (the ``advance`` protocol of
:mod:`segcore.numerics.loop`), so the Python overhead is paid per chunk, not per step.  The
two entry points (:func:`column_advance`, :func:`plane_advance`) release the GIL while they
run: a solve on a worker thread leaves the calling process's other threads free.

The backend is chosen by the environment variable ``SEGCORE_KERNELS`` (``numba`` or
``numpy``; default ``numba`` when it is importable, see :func:`backend`).  Fluxes other than
the cubic/quadratic always take the numpy path.
"""

from __future__ import annotations

import os

import numpy as np

from .._typing import FloatArray
from ..flux import CubicFlux, Flux

try:  # numba is optional (pip install 'segcore[fast]')
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - depends on the environment
    HAVE_NUMBA = False

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        """Stand-in decorator: the plain Python function (never selected as a backend)."""
        if args and callable(args[0]):
            return args[0]
        return lambda f: f


__all__ = ["HAVE_NUMBA", "backend", "LIMITER_CODES", "RK_CODES", "cubic_params",
           "column_advance", "plane_advance"]  # fmt: skip


#: limiter name → kernel code
LIMITER_CODES = {"none": 0, "minmod": 1, "vanleer": 2, "mc": 3, "superbee": 4}
#: time integrator → kernel code
RK_CODES = {"euler": 1, "ssprk2": 2, "ssprk3": 3, "hancock": 4}


def backend(flux: Flux | None = None) -> str:
    """The kernel backend: ``SEGCORE_KERNELS`` (``numba``|``numpy``), default numba if present.

    With ``flux`` given, ``"numpy"`` is returned for fluxes the compiled kernels do not
    cover (everything but the cubic family).  ``ValueError`` names the variable if its value
    is unknown, or asks for numba when it is requested but not importable.
    """
    v = os.environ.get("SEGCORE_KERNELS", "").strip().lower()
    if v not in ("", "numba", "numpy"):
        raise ValueError(f"SEGCORE_KERNELS must be 'numba' or 'numpy', got {v!r}")
    if v == "numba" and not HAVE_NUMBA:
        raise ValueError("SEGCORE_KERNELS=numba needs numba: pip install 'segcore[fast]'")
    name = v or ("numba" if HAVE_NUMBA else "numpy")
    if flux is not None and cubic_params(flux, 1.0) is None:
        return "numpy"
    return name


def cubic_params(flux: Flux, Sr: float) -> FloatArray | None:
    """Kernel parameters (S_r A, γ, φ_max, A, φ_inf or −1, S_r max|F′|, S_r) of a cubic flux."""
    if not isinstance(flux, CubicFlux) or len(flux.critical_points) != 1:
        return None
    pi = flux.phi_inf
    pinf = pi if pi is not None and 0.0 < pi < 1.0 else -1.0
    return np.array([Sr * flux.A, flux.gamma, flux.critical_points[0], flux.A, pinf,
                     Sr * flux.max_abs_dF, Sr])  # fmt: skip


# --------------------------------------------------------------------------- flux, slopes


@njit(cache=True)
def _srF(p: float, k: float, g: float) -> float:
    """S_r F(p) = (S_r A) p (1 − p)(1 − γp), (3.4) part 2, factored (zero at 0 and 1)."""
    t = (1.0 - p) * p
    if g != 0.0:
        t *= 1.0 + p * (-g)
    return t * k


@njit(cache=True)
def _god(ul: float, ur: float, k: float, g: float, c: float) -> float:
    """Exact Godunov flux of −S_r F with its single extremum at c (Osher's form)."""
    a = _srF(max(ul, c), k, g)
    b = _srF(min(ur, c), k, g)
    return -min(a, b)


@njit(cache=True)
def _lim(a: float, b: float, code: int) -> float:
    """The TVD slope σ(Δ₋, Δ₊) of :data:`segcore.numerics.muscl.LIMITERS`."""
    if code == 0:
        return 0.0
    if code == 2:  # van Leer, 2ab/(a + b)
        aa, ab = abs(a), abs(b)
        return (a * ab + aa * b) / (aa + ab + 1e-300)
    if a * b <= 0.0:
        return 0.0
    if code == 1:  # minmod
        return a if abs(a) < abs(b) else b
    if code == 3:  # monotonised central
        s = min(min(2.0 * abs(a), 2.0 * abs(b)), 0.5 * abs(a + b))
        return s if a > 0.0 else -s
    m1 = 2.0 * a if abs(2.0 * a) < abs(b) else b
    m2 = a if abs(a) < abs(2.0 * b) else 2.0 * b
    return m1 if abs(m1) > abs(m2) else m2  # superbee: the larger of the two minmods


@njit(cache=True)
def _half_slopes(v: FloatArray, s: FloatArray, lim: int) -> None:
    """s = σ/2 per cell of a column v with ghosts 1 below and 0 above."""
    n = v.size
    lo = 1.0
    for i in range(n):
        hi = v[i + 1] if i + 1 < n else 0.0
        s[i] = 0.5 * _lim(v[i] - lo, hi - v[i], lim)
        lo = v[i]


@njit(cache=True)
def _speed(v: FloatArray, p: FloatArray) -> float:
    """S_r max|F′| over the hulls of neighbour pairs (ghosts 1 and 0 included)."""
    A, g, pinf = p[3], p[1], p[4]
    n = v.size
    s = 0.0
    straddle = False
    prev = 1.0
    for i in range(n + 1):
        q = v[i] if i < n else 0.0
        d = abs(A * (3.0 * g * q * q - 2.0 * (1.0 + g) * q + 1.0))
        s = max(s, d)
        if pinf > 0.0 and ((prev <= pinf) != (q <= pinf)):
            straddle = True
        prev = q
    if straddle:
        s = max(s, abs(A * (3.0 * g * pinf * pinf - 2.0 * (1.0 + g) * pinf + 1.0)))
    return p[6] * s


# --------------------------------------------------------------------------- 1D operators


@njit(cache=True)
def _seg_rhs(v: FloatArray, out: FloatArray, s: FloatArray, lim: int, p: FloatArray,
             inv_dz: float) -> None:  # fmt: skip
    """out = L(v) = −(G_{i+½} − G_{i−½})/Δz, zero wall fluxes ((2.21), part 2)."""
    n = v.size
    k, g, c = p[0], p[1], p[2]
    if lim != 0:
        _half_slopes(v, s, lim)
    else:
        s[:] = 0.0
    gm = 0.0
    for i in range(n - 1):
        G = _god(v[i] + s[i], v[i + 1] - s[i + 1], k, g, c)
        out[i] = (gm - G) * inv_dz
        gm = G
    out[n - 1] = gm * inv_dz


@njit(cache=True)
def _diff_apply_add(v: FloatArray, out: FloatArray, r: float) -> None:
    """out += Δt D v with r = Δt D_r/Δz² (face fluxes, zero at the walls)."""
    n = v.size
    qm = 0.0
    for i in range(n - 1):
        q = (v[i + 1] - v[i]) * r
        out[i] += q - qm
        qm = q
    out[n - 1] -= qm


@njit(cache=True)
def _thomas(rhs: FloatArray, r: float, cp: FloatArray) -> None:
    """rhs ← (I − Δt D)⁻¹ rhs, tridiagonal (−r, 1 + 2r, −r) with 1 + r at the walls."""
    n = rhs.size
    b = 1.0 + r
    cp[0] = -r / b
    rhs[0] = rhs[0] / b
    for i in range(1, n):
        bi = (1.0 + r if i == n - 1 else 1.0 + 2.0 * r) + r * cp[i - 1]
        cp[i] = -r / bi
        rhs[i] = (rhs[i] + r * rhs[i - 1]) / bi
    for i in range(n - 2, -1, -1):
        rhs[i] -= cp[i] * rhs[i + 1]


@njit(cache=True)
def _stage(v: FloatArray, d: FloatArray, w: FloatArray, dt: float, lim: int, p: FloatArray,
           inv_dz: float, r: float) -> None:  # fmt: skip
    """d = Δ(v): Δt L(v), or (I − Δt D)⁻¹ Δt (L(v) + D v) with diffusion (IMEX stage)."""
    _seg_rhs(v, d, w[0], lim, p, inv_dz)
    for i in range(v.size):
        d[i] *= dt
    if r > 0.0:
        _diff_apply_add(v, d, r)
        _thomas(d, r, w[1])


@njit(cache=True)
def _hancock(v: FloatArray, d: FloatArray, w: FloatArray, dt: float, lim: int, p: FloatArray,
             dz: float, r: float) -> None:  # fmt: skip
    """d = Δφ of one MUSCL–Hancock step (Toro §14.4), plus backward-Euler diffusion."""
    n = v.size
    k, g, c = p[0], p[1], p[2]
    s, lo, hi = w[0], w[1], w[2]
    _half_slopes(v, s, lim)
    h = 0.5 * dt / dz
    for i in range(n):
        a, b = v[i] - s[i], v[i] + s[i]
        df = (_srF(a, k, g) - _srF(b, k, g)) * h
        lo[i] = min(max(a - df, 0.0), 1.0)
        hi[i] = min(max(b - df, 0.0), 1.0)
    gm = 0.0
    q = dt / dz
    for i in range(n - 1):
        G = _god(hi[i], lo[i + 1], k, g, c)
        d[i] = (gm - G) * q
        gm = G
    d[n - 1] = gm * q
    if r > 0.0:
        _diff_apply_add(v, d, r)
        _thomas(d, r, w[3])


@njit(cache=True)
def _kahan(u: FloatArray, comp: FloatArray, delta: FloatArray) -> None:
    """u += delta with per-cell Kahan compensation."""
    for i in range(u.size):
        y = delta[i] - comp[i]
        t = u[i] + y
        comp[i] = (t - u[i]) - y
        u[i] = t


@njit(cache=True)
def _ssp_step(phi: FloatArray, comp: FloatArray, w: FloatArray, dt: float, lim: int, rk: int,
              p: FloatArray, dz: float, r: float) -> None:  # fmt: skip
    """One SSP-RK step (Shu & Osher 1988) of L (+ implicit D) from Euler stages."""
    n = phi.size
    d0, d1, d2, v = w[4], w[5], w[6], w[7]
    inv_dz = 1.0 / dz
    if rk == 4:
        _hancock(phi, d0, w, dt, lim, p, dz, r)
    else:
        _stage(phi, d0, w, dt, lim, p, inv_dz, r)
    if rk == 2 or rk == 3:
        for i in range(n):
            v[i] = phi[i] + d0[i]
        _stage(v, d1, w, dt, lim, p, inv_dz, r)
        if rk == 2:
            for i in range(n):
                d0[i] = (d0[i] + d1[i]) * 0.5
        else:
            for i in range(n):
                v[i] = phi[i] + 0.25 * (d0[i] + d1[i])
            _stage(v, d2, w, dt, lim, p, inv_dz, r)
            for i in range(n):
                d0[i] = (d0[i] + d1[i]) / 6.0 + (2.0 / 3.0) * d2[i]
    _kahan(phi, comp, d0)


@njit(cache=True, nogil=True)  # the explorer runs it on worker threads
def column_advance(phi: FloatArray, comp: FloatArray, w: FloatArray, state: FloatArray,
                   t: float, target: float, max_steps: int, nu: float, dz: float, lim: int,
                   rk: int, p: FloatArray, Dr: float) -> tuple[float, int]:  # fmt: skip
    """Up to ``max_steps`` CFL-adaptive steps of φ_t + (−S_r F)_z = (D_r φ_z)_z towards target.

    ``w`` is (8, n) work space; ``state[0]`` is 1 once the local wave-speed bound has reached
    the global one S_r max|F′| (it can never exceed it, so it is not evaluated again).
    """
    smax = p[5]
    steps = 0
    while t < target * (1.0 - 1e-15) and steps < max_steps:
        s = smax if state[0] > 0.0 else _speed(phi, p)
        if s >= smax:
            state[0] = 1.0
        dt = target - t if s == 0.0 else min(nu * dz / s, target - t)
        _ssp_step(phi, comp, w, dt, lim, rk, p, dz, dt * Dr / (dz * dz))
        t += dt
        steps += 1
    return t, steps


# --------------------------------------------------------------------------- 2D (x, z) plane


@njit(cache=True)
def _plane_speed(v: FloatArray, p: FloatArray) -> float:
    """S_r max|F′| over the vertical face hulls of every column (ghost rows 1 and 0)."""
    A, g, pinf = p[3], p[1], p[4]
    nz, nx = v.shape
    s = max(abs(A), abs(A * (3.0 * g - 2.0 * (1.0 + g) + 1.0)))  # the ghosts 0 and 1
    straddle = pinf > 0.0  # the ghost pair (1 below, 0 above) brackets φ_inf
    for j in range(nz):
        for i in range(nx):
            q = v[j, i]
            s = max(s, abs(A * (3.0 * g * q * q - 2.0 * (1.0 + g) * q + 1.0)))
    if straddle:
        s = max(s, abs(A * (3.0 * g * pinf * pinf - 2.0 * (1.0 + g) * pinf + 1.0)))
    return p[6] * s


@njit(cache=True)
def _seg_rows(v: FloatArray, out: FloatArray, s: FloatArray, gp: FloatArray, lim: int,
              p: FloatArray, inv_dz: float) -> None:  # fmt: skip
    """out = −(G_{j+½} − G_{j−½})/Δz along z (axis 0), every column at once."""
    nz, nx = v.shape
    k, g, c = p[0], p[1], p[2]
    for j in range(nz):
        for i in range(nx):
            if lim == 0:
                s[j, i] = 0.0
            else:
                lo = v[j - 1, i] if j > 0 else 1.0
                hi = v[j + 1, i] if j < nz - 1 else 0.0
                s[j, i] = 0.5 * _lim(v[j, i] - lo, hi - v[j, i], lim)
    gp[:] = 0.0
    for j in range(nz - 1):
        for i in range(nx):
            G = _god(v[j, i] + s[j, i], v[j + 1, i] - s[j + 1, i], k, g, c)
            out[j, i] = (gp[i] - G) * inv_dz
            gp[i] = G
    for i in range(nx):
        out[nz - 1, i] = gp[i] * inv_dz


@njit(cache=True)
def _adv_rows(v: FloatArray, out: FloatArray, rows: FloatArray, u: FloatArray,
              left: FloatArray, right: FloatArray, belt: bool, lim: int,
              dx: float) -> float:  # fmt: skip
    """out += MUSCL upwind −(û φ)_x per row; returns the net inflow Σ_j (F_{½} − F_{nx+½})."""
    nz, nx = v.shape
    e, sx, fl = rows[0], rows[1], rows[2]
    net = 0.0
    for j in range(nz):
        uj = u[j]
        pos = uj > 0.0
        for i in range(nx):
            e[i + 2] = v[j, i]
        if belt:  # inflow state where û points inwards, zero gradient where it points out
            e[0] = e[1] = left[j] if pos else v[j, 0]
            e[nx + 2] = e[nx + 3] = v[j, nx - 1] if pos else right[j]
        else:  # periodic
            e[0], e[1] = v[j, nx - 2], v[j, nx - 1]
            e[nx + 2], e[nx + 3] = v[j, 0], v[j, 1]
        for m in range(nx + 2):  # slopes of e[1 : nx + 3]
            sx[m] = 0.5 * _lim(e[m + 1] - e[m], e[m + 2] - e[m + 1], lim)
        for f in range(nx + 1):
            if pos:
                fl[f] = uj * (e[f + 1] + sx[f])
            else:
                fl[f] = uj * (e[f + 2] - sx[f + 1])
        for i in range(nx):
            out[j, i] += (fl[i] - fl[i + 1]) / dx
        net += fl[0] - fl[nx]
    return net


@njit(cache=True)
def _thomas_rows(d: FloatArray, r: float, cp: FloatArray, bi: FloatArray) -> None:
    """d ← (I − Δt D)⁻¹ d along z for every column (one factorisation, r = Δt D_r/Δz²)."""
    nz, nx = d.shape
    for j in range(nz):
        b = 1.0 + r if (j == 0 or j == nz - 1) else 1.0 + 2.0 * r
        if j > 0:
            b += r * cp[j - 1]
        cp[j] = -r / b
        bi[j] = 1.0 / b
    for i in range(nx):
        d[0, i] = d[0, i] * bi[0]
    for j in range(1, nz):
        for i in range(nx):
            d[j, i] = (d[j, i] + r * d[j - 1, i]) * bi[j]
    for j in range(nz - 2, -1, -1):
        for i in range(nx):
            d[j, i] -= cp[j] * d[j + 1, i]


@njit(cache=True)
def _plane_stage(v: FloatArray, d: FloatArray, w: FloatArray, rows: FloatArray, dt: float,
                 geo: tuple, p: FloatArray, r: float) -> float:  # fmt: skip
    """d = Δ(v) of one Euler/IMEX stage of (1.1), part 4; returns the stage inflow × Δt."""
    u, left, right, belt, lim, dx, dz = geo
    nz, nx = v.shape
    _seg_rows(v, d, w[4], rows[3], lim, p, 1.0 / dz)
    net = _adv_rows(v, d, rows, u, left, right, belt, lim, dx)
    if r > 0.0:
        for j in range(nz):
            for i in range(nx):
                d[j, i] *= dt
        for j in range(nz - 1):  # + Δt D v, face fluxes zero at the walls
            for i in range(nx):
                q = (v[j + 1, i] - v[j, i]) * r
                d[j, i] += q
                d[j + 1, i] -= q
        _thomas_rows(d, r, rows[4], rows[5])
    else:
        for j in range(nz):
            for i in range(nx):
                d[j, i] *= dt
    return net * dt * dz


@njit(cache=True)
def _plane_step(phi: FloatArray, comp: FloatArray, w: FloatArray, rows: FloatArray, dt: float,
                rk: int, geo: tuple, p: FloatArray, r: float, roundoff: float,
                acc: FloatArray) -> None:  # fmt: skip
    """One SSP-RK step, Kahan update and round-off flush (``_flush_roundoff`` of solver2d)."""
    n = phi.size
    a, c, d0, d1, d2, v = phi.reshape(n), comp.reshape(n), w[0], w[1], w[2], w[3]
    fv, f0, f1, f2 = v.reshape(n), d0.reshape(n), d1.reshape(n), d2.reshape(n)
    inflow = _plane_stage(phi, d0, w, rows, dt, geo, p, r)
    if rk == 2 or rk == 3:
        for m in range(a.size):
            fv[m] = a[m] + f0[m]
        i1 = _plane_stage(v, d1, w, rows, dt, geo, p, r)
        if rk == 2:
            inflow = 0.5 * inflow + 0.5 * i1
            for m in range(a.size):
                f0[m] = (f0[m] + f1[m]) * 0.5
        else:
            for m in range(a.size):
                fv[m] = a[m] + 0.25 * (f0[m] + f1[m])
            i2 = _plane_stage(v, d2, w, rows, dt, geo, p, r)
            inflow = inflow / 6.0 + i1 / 6.0 + (2.0 / 3.0) * i2
            for m in range(a.size):
                f0[m] = (f0[m] + f1[m]) / 6.0 + (2.0 / 3.0) * f2[m]
    acc[0] += inflow
    flushed = 0.0
    for m in range(a.size):
        y = f0[m] - c[m]
        t = a[m] + y
        c[m] = (t - a[m]) - y
        if t < 0.0 and t >= -roundoff:
            flushed -= t
            t = 0.0
            c[m] = 0.0
        elif t > 1.0 and t <= 1.0 + roundoff:
            flushed += 1.0 - t
            t = 1.0
            c[m] = 0.0
        a[m] = t
    acc[1] += flushed


@njit(cache=True, nogil=True)  # the explorer runs it on worker threads
def plane_advance(phi: FloatArray, comp: FloatArray, w: FloatArray, rows: FloatArray,
                  acc: FloatArray, t: float, target: float, max_steps: int, nu: float,
                  rk: int, geo: tuple, p: FloatArray, umax: float, Dr: float,
                  roundoff: float) -> tuple[float, int]:  # fmt: skip
    """Up to ``max_steps`` CFL-adaptive steps of the (x, z) solver towards ``target``.

    ``acc[0]`` accumulates the net inflow through x₀ and x₁ and ``acc[1]`` the flushed
    round-off mass (both per unit cell area × cell area when multiplied by Δx Δz outside).
    """
    dx, dz = geo[5], geo[6]
    steps = 0
    while t < target * (1.0 - 1e-15) and steps < max_steps:
        rate = umax / dx + _plane_speed(phi, p) / dz
        dt = target - t if rate == 0.0 else min(nu / rate, target - t)
        _plane_step(phi, comp, w, rows, dt, rk, geo, p, dt * Dr / (dz * dz), roundoff, acc)
        t += dt
        steps += 1
    return t, steps
