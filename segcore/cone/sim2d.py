"""Two-dimensional (r, θ) depth-averaged spreading on a cone: §5.4, part 5 of Gajjar's thesis.

An exploratory extension of :mod:`segcore.cone.simulation` to the full system (5.73)–(5.75) on
a periodic wedge 0 ≤ θ < Θ of the cone (metric M = r cos ζ), written per unit surface area::

    ∂_t h + (1/r)∂_r(r h ū_r) + (1/M)∂_θ(h ū_θ) = 0,
    ∂_t(hū_r) + (1/r)∂_r(r(hū_r² + ½g'h²)) + (1/M)∂_θ(hū_rū_θ)
        = ½g'h²/r + hū_θ²/r + g'h(tan ζ − μ_b ū_r/|ū|) + viscous (5.74),
    ∂_t(hū_θ) + (1/r)∂_r(r hū_rū_θ) + (1/M)∂_θ(hū_θ² + ½g'h²)
        = −hū_rū_θ/r − g'h μ_b ū_θ/|ū| + viscous (5.75),

with the depth-averaged stress hτ̄ = ν h^{3/2} D̄ of (5.70)–(5.72):
τ_rr = νh^{3/2}∂_rū_r, τ_θθ = νh^{3/2}((1/M)∂_θū_θ + ū_r/r),
τ_rθ = ½νh^{3/2}(∂_rū_θ + (1/M)∂_θū_r − ū_θ/r).  The numerics are those of the axisymmetric
solver applied direction by direction (HLL, minmod MUSCL, Heun, implicit gravity–friction step
with the friction along −ū/|ū|, frozen faces between resting cells); the gate flux may carry a
small azimuthal modulation to seed transverse perturbations.  Without a modulation the run is
axisymmetric and reproduces :class:`~segcore.cone.simulation.ConeSimulation`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .fv import gate_depth, hoop, minmod
from .material import Material
from .simulation import ConeSimConfig

__all__ = ["Cancelled", "Cone2DResult", "ConeSimulation2D", "front_modulation", "front_radii"]


def _recon(h: np.ndarray, v: list[np.ndarray], h_dry: float, periodic: bool):
    """MUSCL face states along the last axis; periodic adds the wrap-around face."""
    n = h.shape[-1]
    if periodic:  # two ghost cells each side, so the wrap-around faces see limited slopes
        pad = lambda a: np.concatenate([a[..., -2:], a, a[..., :2]], axis=-1)  # noqa: E731
        h, v = pad(h), [pad(a) for a in v]
    d = np.diff(h, axis=-1)
    sh = np.zeros_like(h)
    sh[..., 1:-1] = minmod(d[..., :-1], d[..., 1:])
    wet = h > h_dry
    inner = wet[..., 1:-1] & wet[..., :-2] & wet[..., 2:]
    out_v = []
    for a in v:
        da = np.diff(a, axis=-1)
        s = np.zeros_like(a)
        s[..., 1:-1] = np.where(inner, minmod(da[..., :-1], da[..., 1:]), 0.0)
        out_v.append((a[..., :-1] + 0.5 * s[..., :-1], a[..., 1:] - 0.5 * s[..., 1:]))
    hL, hR = h[..., :-1] + 0.5 * sh[..., :-1], h[..., 1:] - 0.5 * sh[..., 1:]
    if periodic:  # padded faces 2 … n+1 are the n faces θ_{j+1/2} between cells j, j+1
        sl = slice(2, n + 2)
        hL, hR = hL[..., sl], hR[..., sl]
        out_v = [(a[..., sl], b[..., sl]) for a, b in out_v]
        sh = sh[..., 2:-2]
    return hL, hR, out_v, sh


def _hll3(hL, unL, utL, hR, unR, utR, gn, h_dry):
    """HLL flux of (h, h u_n, h u_t) normal to a face; returns (F_h, F_n, F_t, max speed)."""
    wL, wR = hL > h_dry, hR > h_dry
    hL, hR = np.where(wL, hL, 0.0), np.where(wR, hR, 0.0)
    unL, unR = np.where(wL, unL, 0.0), np.where(wR, unR, 0.0)
    utL, utR = np.where(wL, utL, 0.0), np.where(wR, utR, 0.0)
    cL, cR = np.sqrt(gn * hL), np.sqrt(gn * hR)
    sL = np.where(wL, np.minimum(unL - cL, unR - cR), unR - 2.0 * cR)
    sR = np.where(wR, np.maximum(unL + cL, unR + cR), unL + 2.0 * cL)
    UL = (hL, hL * unL, hL * utL)
    UR = (hR, hR * unR, hR * utR)
    FL = (hL * unL, hL * unL * unL + 0.5 * gn * hL * hL, hL * unL * utL)
    FR = (hR * unR, hR * unR * unR + 0.5 * gn * hR * hR, hR * unR * utR)
    den = np.where(sR - sL > 0, sR - sL, 1.0)
    dry = ~(wL | wR)
    out = []
    for ul, ur, fl, fr in zip(UL, UR, FL, FR, strict=True):
        mid = (sR * fl - sL * fr + sL * sR * (ur - ul)) / den
        f = np.where(sL >= 0, fl, np.where(sR <= 0, fr, mid))
        out.append(np.where(dry, 0.0, f))
    smax = np.where(dry, 0.0, np.maximum(np.abs(sL), np.abs(sR)))
    return out[0], out[1], out[2], smax


class Cancelled(Exception):
    """Raised inside a run when its ``cancel`` callback returns True."""


@dataclass
class Cone2DResult:
    """Snapshots of a 2D run: h, ū_r, ū_θ with shape (nt, nθ, nr) (SI)."""

    r: np.ndarray
    theta: np.ndarray
    t: np.ndarray
    h: np.ndarray
    ur: np.ndarray
    ut: np.ndarray
    mass_error: float
    steps: int
    runtime_s: float


class ConeSimulation2D:
    """The (r, θ) solver on a periodic wedge of angle ``wedge`` with ``n_theta`` cells.

    ``seed`` is the relative amplitude of a random azimuthal modulation of the gate flux
    (zero mean, so the total flux stays Q); ``bed_noise`` that of a static random factor
    1 + ε ξ(r, θ) on every basal friction coefficient (a heterogeneous bed, ξ uniform in
    [−1, 1] per cell); ``rng_seed`` makes both reproducible.
    """

    def __init__(
        self,
        config: ConeSimConfig,
        n_theta: int = 32,
        wedge: float = np.pi / 8,
        seed: float = 0.0,
        rng_seed: int = 0,
        bed_noise: float = 0.0,
    ) -> None:
        if not (isinstance(n_theta, int) and n_theta >= 4):
            raise ValueError(f"n_theta must be an integer number of cells ≥ 4, got {n_theta}")
        if not (0 < wedge <= 2 * np.pi):
            raise ValueError(f"wedge must be an angle in (0, 2π], got {wedge}")
        if not (0 <= seed < 1):
            raise ValueError(f"seed must be a relative amplitude in [0, 1), got {seed}")
        if not (0 <= bed_noise < 0.5):
            raise ValueError(f"bed_noise must be a relative amplitude in [0, 0.5), got {bed_noise}")
        self.cfg = c = config
        self.m: Material = c.material
        self.cz = float(np.cos(self.m.zeta))
        self.edges = np.linspace(c.r0, c.R, c.n + 1)
        self.dr = float(self.edges[1] - self.edges[0])
        self.rc = 0.5 * (self.edges[1:] + self.edges[:-1])
        self.dth = wedge / n_theta
        self.theta = (np.arange(n_theta) + 0.5) * self.dth
        self.area = self.cz * self.dth * 0.5 * (self.edges[1:] ** 2 - self.edges[:-1] ** 2)
        shape = (n_theta, c.n)
        self.h, self.qr, self.qt = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        self.gn, self.tan, self.h_dry = self.m.g_normal, self.m.tan_zeta, 1e-9
        self.visc = self.m.viscosity if c.viscous else 0.0
        rng = np.random.default_rng(rng_seed)
        self.fric = 1.0 + bed_noise * rng.uniform(-1.0, 1.0, shape) if bed_noise else 1.0
        noise = rng.standard_normal(n_theta)
        noise = noise - noise.mean()
        noise = noise / max(np.abs(noise).max(), 1e-300)
        # per unit face length, as in the axisymmetric solver: r₀ q_in = Q/2π on average
        self.q_in = c.Q / (2 * np.pi * c.r0) * (1.0 + seed * noise)
        self.h_in = (self.q_in / self.m.U0) ** 0.4  # Bagnold depth carrying q_in (CFL only)
        self.t, self.t_off, self.steps, self.mass_in = 0.0, c.V / c.Q, 0, 0.0

    def _vel(self, h, q):
        wet = h > self.h_dry
        return np.where(wet, q / np.where(wet, h, 1.0), 0.0)

    def mass(self) -> float:
        return float(np.sum(self.h * self.area))

    def _rhs(self, h, qr, qt, fr_r, fr_t, inflow):
        gn, dr, cz, dth, e = self.gn, self.dr, self.cz, self.dth, self.edges
        ur, ut = self._vel(h, qr), self._vel(h, qt)
        # radial faces
        hL, hR, ((urL, urR), (utL, utR)), sh = _recon(h, [ur, ut], self.h_dry, False)
        fh, fn, ft, s_r = _hll3(hL, urL, utL, hR, urR, utR, gn, self.h_dry)
        fh = np.where(fr_r, 0.0, fh)
        fn = np.where(fr_r, 0.25 * gn * (h[:, :-1] ** 2 + h[:, 1:] ** 2), fn)
        ft = np.where(fr_r, 0.0, ft)
        nth = h.shape[0]
        Fh, Fn, Ft = (np.zeros((nth, h.shape[1] + 1)) for _ in range(3))
        Fh[:, 1:-1], Fn[:, 1:-1], Ft[:, 1:-1] = fh, fn, ft
        if inflow:
            for j in range(nth):  # gate: flux q_in(θ), depth from the outgoing invariant
                hb = gate_depth(self.q_in[j], gn, float(h[j, 0]), float(ur[j, 0]))
                Fh[j, 0], Fn[j, 0] = self.q_in[j], self.q_in[j] ** 2 / hb + 0.5 * gn * hb * hb
        else:
            Fn[:, 0] = 0.5 * gn * h[:, 0] ** 2
        uo = np.maximum(ur[:, -1], 0.0)
        Fh[:, -1] = h[:, -1] * uo
        Fn[:, -1] = h[:, -1] * uo * uo + 0.5 * gn * h[:, -1] ** 2
        Ft[:, -1] = h[:, -1] * uo * ut[:, -1]
        L = e * cz * dth  # radial face lengths
        dh = -(L[1:] * Fh[:, 1:] - L[:-1] * Fh[:, :-1]) / self.area
        dqr = -(L[1:] * Fn[:, 1:] - L[:-1] * Fn[:, :-1]) / self.area
        dqt = -(L[1:] * Ft[:, 1:] - L[:-1] * Ft[:, :-1]) / self.area
        dqr += hoop(h, sh, gn, dr) * cz * dth / self.area + h * ut * ut / self.rc
        dqt -= h * ur * ut / self.rc
        # azimuthal faces (periodic), normal velocity ū_θ
        gL, gR, ((tL, tR), (rL, rR)), _ = _recon(h.T, [ut.T, ur.T], self.h_dry, True)
        gh, gn_, gt, s_t = _hll3(gL, tL, rL, gR, tR, rR, gn, self.h_dry)
        hT = h.T
        hN = np.roll(hT, -1, axis=-1)
        fz = fr_t.T
        gh = np.where(fz, 0.0, gh)
        gn_ = np.where(fz, 0.25 * gn * (hT**2 + hN**2), gn_)
        gt = np.where(fz, 0.0, gt)
        # face j+1/2 is between θ-cells j and j+1: divergence G_{j+1/2} − G_{j−1/2}
        div = lambda G: (G - np.roll(G, 1, axis=-1)).T * dr / self.area  # noqa: E731
        dh -= div(gh)
        dqt -= div(gn_)
        dqr -= div(gt)
        if self.visc > 0:
            self._viscous(h, ur, ut, dqr, dqt)
        gate = np.abs(ur[:, 0]) + np.sqrt(gn * np.maximum(self.h_in, h[:, 0]))
        speed = max(s_r.max(), gate.max()) / dr + (s_t.T / (self.rc * cz * dth)).max()
        return dh, dqr, dqt, speed, float(np.sum(Fh[:, 0] * L[0]))

    def _viscous(self, h, ur, ut, dqr, dqt):
        """(5.74)–(5.75) viscous terms: divergence of hτ̄ = νh^{3/2}D̄ by central differences."""
        nu, dr, cz, dth, r, e = self.visc, self.dr, self.cz, self.dth, self.rc, self.edges
        k = nu * h * np.sqrt(h)
        M = r * cz
        dth_c = lambda a: (np.roll(a, -1, 0) - np.roll(a, 1, 0)) / (2 * dth)  # noqa: E731
        dr_c = lambda a: np.gradient(a, dr, axis=1)  # noqa: E731
        # radial faces: τ_rr, τ_rθ
        kf = np.minimum(k[:, :-1], k[:, 1:])
        ef = e[1:-1]
        Mf = ef * cz
        tau_rr = kf * np.diff(ur, axis=1) / dr
        avg = lambda a: 0.5 * (a[:, :-1] + a[:, 1:])  # noqa: E731
        tau_rt_r = 0.5 * kf * (np.diff(ut, axis=1) / dr + avg(dth_c(ur)) / Mf - avg(ut) / ef)
        face = lambda f: np.pad(f * ef, ((0, 0), (1, 1)))  # noqa: E731
        divr = lambda f: (face(f)[:, 1:] - face(f)[:, :-1]) / (r * dr)  # noqa: E731
        # azimuthal faces: τ_θθ, τ_θr (face j+1/2)
        kt = np.minimum(k, np.roll(k, -1, 0))
        a = lambda f: 0.5 * (f + np.roll(f, -1, 0))  # noqa: E731
        tau_tt = kt * ((np.roll(ut, -1, 0) - ut) / (dth * M) + a(ur) / r)
        tau_tr = 0.5 * kt * ((np.roll(ur, -1, 0) - ur) / (dth * M) + a(dr_c(ut)) - a(ut) / r)
        divt = lambda f: (f - np.roll(f, 1, 0)) / (dth * M)  # noqa: E731
        tt_c = k * (dth_c(ut) / M + ur / r)
        rt_c = 0.5 * k * (dr_c(ut) + dth_c(ur) / M - ut / r)
        dqr += divr(tau_rr) + divt(tau_tr) - tt_c / r
        dqt += divr(tau_rt_r) + divt(tau_tt) + rt_c / r

    def _source(self, h, qr, qt, static, dt):
        """Gravity along e_r and friction along −ū/|ū|, backward Euler as in the 1D solver."""
        gn, m = self.gn, self.m
        wet = h > self.h_dry
        hs = np.where(wet, h, 1.0)
        ar = np.where(wet, qr / hs, 0.0) + dt * gn * self.tan
        at = np.where(wet, qt / hs, 0.0)
        A = np.hypot(ar, at)
        c = np.sqrt(gn * hs)
        us = m.beta * hs * c / m.L
        f = self.fric  # heterogeneous bed: μ_b → f μ_b
        b = A - dt * gn * m.mu1 * f
        B = us - b + dt * gn * (m.mu2 - m.mu1) * f
        disc = np.sqrt(B * B + 4.0 * np.maximum(b, 0.0) * us)
        u_dyn = np.where(b > 0, 2.0 * np.maximum(b, 0.0) * us / np.maximum(B + disc, 1e-300), 0.0)
        u_dyn = np.where((b > 0) & (B < 0), 0.5 * (disc - B), u_dyn)
        Fr = u_dyn / c
        mu_int = m.mu_basal(hs, np.minimum(Fr, m.beta * (1 - 1e-12)))
        u_int = np.clip(A - dt * gn * mu_int * f, 0.0, m.beta * c)
        u = np.where(Fr >= m.beta, u_dyn, u_int)
        u = np.where((static & (A <= dt * gn * m.mu_start(hs) * f)) | ~wet, 0.0, u)
        g = np.where(A > 0, u / np.where(A > 0, A, 1.0), 0.0)
        return h * ar * g, h * at * g

    def step(self, dt_max: float) -> float:
        h0, r0_, t0_ = self.h, self.qr, self.qt
        static = (r0_ == 0.0) & (t0_ == 0.0)
        fr_r = static[:, :-1] & static[:, 1:]
        fr_t = static & np.roll(static, -1, axis=0)
        inflow = self.t < self.t_off
        k1 = self._rhs(h0, r0_, t0_, fr_r, fr_t, inflow)
        dt = self.cfg.cfl / max(k1[3], 1e-12)
        if self.visc > 0 and np.max(h0) > 0:
            dx = min(self.dr, self.rc[0] * self.cz * self.dth)
            dt = min(dt, 0.2 * dx * dx / (self.visc * np.sqrt(np.max(h0))))
        dt = min(dt, dt_max, max(self.t_off - self.t, 1e-12) if inflow else dt_max)
        hs = np.maximum(h0 + dt * k1[0], 0.0)
        qrs, qts = r0_ + dt * k1[1], t0_ + dt * k1[2]
        k2 = self._rhs(hs, qrs, qts, fr_r, fr_t, inflow)
        h1 = np.maximum(0.5 * (h0 + hs + dt * k2[0]), 0.0)
        qr1 = 0.5 * (r0_ + qrs + dt * k2[1])
        qt1 = 0.5 * (t0_ + qts + dt * k2[2])
        self.mass_in += dt * 0.5 * (k1[4] + k2[4])
        self.qr, self.qt = self._source(h1, qr1, qt1, static, dt)
        self.h = h1
        self.t += dt
        self.steps += 1
        return dt

    def run(
        self, t_end: float, dt_out: float = 0.5, cancel: Callable[[], bool] | None = None
    ) -> Cone2DResult:
        """Advance to t_end, storing snapshots every dt_out (no outflow accounting: R ≫ r_f).

        ``cancel`` is asked every 20 steps; when it returns True :class:`Cancelled` is raised.
        """
        start = time.perf_counter()
        m0, in0 = self.mass(), self.mass_in
        t_out = np.arange(self.t, t_end + 1e-9, dt_out)
        H, UR, UT = [], [], []
        for k, tk in enumerate(t_out):
            while k > 0 and self.t < tk - 1e-12:
                self.step(tk - self.t)
                if cancel is not None and self.steps % 20 == 0 and cancel():
                    raise Cancelled
            H.append(self.h.copy())
            UR.append(self._vel(self.h, self.qr))
            UT.append(self._vel(self.h, self.qt))
        added = self.mass_in - in0
        err = abs(self.mass() - m0 - added) / max(m0 + added, 1e-30)
        return Cone2DResult(
            self.rc.copy(), self.theta.copy(), t_out, np.array(H), np.array(UR), np.array(UT),
            err, self.steps, time.perf_counter() - start,
        )  # fmt: skip


def front_radii(res: Cone2DResult, h_front: float = 5e-5) -> np.ndarray:
    """r_f(θ) per snapshot: where each θ-row crosses ``h_front``, interpolated between cells.

    Linear between the last wet cell and the next (as :meth:`ConeSimulation.front`), so
    sub-cell modulations are seen.
    """
    h = res.h
    n = h.shape[-1]
    wet = h >= h_front
    last = np.where(wet.any(axis=-1), n - 1 - np.argmax(wet[..., ::-1], axis=-1), 0)
    nxt = np.minimum(last + 1, n - 1)
    a = np.take_along_axis(h, last[..., None], axis=-1)[..., 0]
    b = np.take_along_axis(h, nxt[..., None], axis=-1)[..., 0]
    dr = res.r[1] - res.r[0]
    frac = np.where((a > b) & (nxt > last), (a - h_front) / np.where(a > b, a - b, 1.0), 0.0)
    return res.r[last] + dr * np.clip(frac, 0.0, 1.0)


def front_modulation(res: Cone2DResult, h_front: float = 5e-5) -> tuple[np.ndarray, np.ndarray]:
    """Mean front radius and its relative azimuthal standard deviation at each snapshot.

    The front of each θ-row is :func:`front_radii`.
    """
    rf = front_radii(res, h_front)
    mean = rf.mean(axis=-1)
    return mean, rf.std(axis=-1) / np.maximum(mean, 1e-300)
