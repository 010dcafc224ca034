"""Time-dependent axisymmetric spreading on a cone: the depth-averaged μ(I) model of §5.4.

Part 5 of Gajjar's thesis states the depth-averaged equations (5.73)–(5.75) and leaves their
solution as future work.  This module solves the axisymmetric case (∂_θ = 0, ū_θ = 0): mass and
radial momentum (see :mod:`segcore.cone.fv` for the discrete form) with

* basal friction of Pouliquen & Forterre (2002) in three regimes (dynamic for Fr ≥ β,
  intermediate for Fr < β, static threshold μ_start(h)), :meth:`Material.mu_basal`;
* the depth-averaged viscous term of (5.70)–(5.72);
* a constant volume flux Q entering at the gate radius r₀, switched off once the hopper volume V
  has left (t = V/Q), after which the gate is a wall;
* free outflow at the cone's rim.

Numerics: HLL fluxes with dry-bed speeds, minmod MUSCL (second order) or first order, Heun
(SSP-RK2) in time with a CFL-adaptive step that also respects the explicit viscous limit (HLL
and minmod keep h ≥ 0 under it; round-off negatives are clipped and show in the mass error).
Gravity and basal friction are then integrated together by backward Euler, solved in closed
form per cell, which keeps the friction–gravity balance of the Bagnold state exact however
large the step.  A cell at rest moves only if the driving force exceeds μ_start(h) g' h; faces
whose two cells were at rest at the start of a step carry no mass, so a stopped deposit stays
stopped exactly (bitwise).  Everything is SI.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from .fv import gate_depth, hll_flux, hoop, reconstruct, viscous_face_flux
from .material import Material, table_a_material
from .steady import check_flux, metric_factor

__all__ = ["ConeSimConfig", "ConeSimResult", "ConeSimulation", "simulate", "GATE_RADIUS"]

#: Default gate radius (m): the 79 mm gate's outer radius (§5.1.1); the hopper's is 31.5 mm.
GATE_RADIUS = 0.0395
#: Apex-to-rim distance of the cone (m), §5.1.1.
RIM_RADIUS = 0.5084
#: Hopper fill volume (m³), Table A.
FILL_VOLUME = 500e-6


class FrictionLaw(Protocol):
    """What the friction step reads: :class:`Material`, or per-cell coefficients (5.85)."""

    @property
    def beta(self) -> float: ...
    @property
    def L(self) -> float: ...
    @property
    def mu1(self) -> float | np.ndarray: ...
    @property
    def mu2(self) -> float | np.ndarray: ...
    def mu_start(self, h: np.ndarray) -> np.ndarray: ...
    def mu_basal(self, h: np.ndarray, Fr: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class ConeSimConfig:
    """Parameters of one axisymmetric run (SI units).

    Parameters
    ----------
    Q : float
        Volume flux out of the gate (m³/s), > 0.
    t_end : float
        Simulated time (s), > 0.
    n : int
        Number of cells between r₀ and R (≥ 20).
    material : Material
        Friction law and grains (default Table A).
    r0, R : float
        Gate radius and rim radius (m), 0 < r₀ < R.
    V : float
        Hopper volume (m³); the source stops at t = V/Q.
    order, cfl : int, float
        1 (first order) or 2 (MUSCL–Heun); Courant number in (0, 0.5].
    viscous : bool
        Include the depth-averaged viscous term (5.70)–(5.72).
    h_front, dt_out : float
        Thickness (m) that marks the front r_f; interval of the stored snapshots (s).
    metric : str
        "thesis": r₀ q_in = Q/2π as (5.58) is printed; "cone": r₀ q_in cos ζ = Q/2π, the
        conical metric M = r cos ζ (see :data:`segcore.cone.steady.METRICS`).
    """

    Q: float
    t_end: float
    n: int = 400
    material: Material = field(default_factory=table_a_material)
    r0: float = GATE_RADIUS
    R: float = RIM_RADIUS
    V: float = FILL_VOLUME
    order: int = 2
    cfl: float = 0.45
    viscous: bool = True
    h_front: float = 5e-5
    dt_out: float = 0.1
    metric: str = "thesis"

    def __post_init__(self) -> None:
        check_flux(self.Q)
        if not (np.isfinite(self.t_end) and self.t_end > 0):
            raise ValueError(f"t must be a positive time in (0, inf) s, got {self.t_end}")
        if not (isinstance(self.n, int | np.integer) and 20 <= self.n <= 200_000):
            raise ValueError(f"n must be an integer number of cells in [20, 200000], got {self.n}")
        if not (np.isfinite(self.r0) and self.r0 > 0):
            raise ValueError(f"r0 must be a positive gate radius in (0, R), got {self.r0}")
        if not (np.isfinite(self.R) and self.R > self.r0):
            raise ValueError(f"R must be a rim radius in (r0, inf), got {self.R}")
        if not (np.isfinite(self.V) and self.V > 0):
            raise ValueError(f"V must be a positive volume in (0, inf), got {self.V}")
        if self.order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {self.order}")
        if not (0 < self.cfl <= 0.5):
            raise ValueError(f"cfl must lie in (0, 0.5], got {self.cfl}")
        if not (self.h_front > 0):
            raise ValueError(f"h_front must be a positive thickness, got {self.h_front}")
        if not (self.dt_out > 0):
            raise ValueError(f"dt_out must be a positive interval, got {self.dt_out}")
        metric_factor(self.material, self.metric)


@dataclass
class ConeSimResult:
    """Snapshots and diagnostics of a run (SI)."""

    config: ConeSimConfig
    r: np.ndarray  # cell centres (n,)
    t: np.ndarray  # snapshot times (nt,)
    h: np.ndarray  # (nt, n)
    u: np.ndarray  # (nt, n)
    r_front: np.ndarray  # (nt,)
    front_speed: np.ndarray  # (nt,)
    h_max: np.ndarray  # running maximum of h over all steps (n,)
    r_thin: float | None  # first radius where the layer never exceeded h_start
    mass: float  # volume in the domain at the end (per radian)
    mass_in: float
    mass_out: float
    mass_error: float  # relative
    steps: int
    runtime_s: float
    cancelled: bool = False
    min_h: float = 0.0


class ConeSimulation:
    """Solver state for one configuration; :meth:`run` advances it.

    The state may be set directly (``h``, ``q`` arrays on the cells) before running, e.g. for a
    layer released on the slope; ``source`` switches the gate inflow on or off.
    """

    def __init__(self, config: ConeSimConfig, source: bool = True) -> None:
        self.cfg = c = config
        self.m = c.material
        self.edges = np.linspace(c.r0, c.R, c.n + 1)
        self.dr = float(self.edges[1] - self.edges[0])
        self.rc = 0.5 * (self.edges[1:] + self.edges[:-1])
        self.area = 0.5 * (self.edges[1:] ** 2 - self.edges[:-1] ** 2)  # per radian
        self.h = np.zeros(c.n)
        self.q = np.zeros(c.n)
        self.t = 0.0
        self.source = source
        self.h_dry = 1e-9
        self.gn = self.m.g_normal
        self.tan = self.m.tan_zeta
        self.visc = self.m.viscosity if c.viscous else 0.0
        self.Q0 = c.Q / (2.0 * np.pi * metric_factor(self.m, c.metric))
        # inflow state at the gate: the Bagnold depth carrying the flux, (5.56)+(5.58)
        self.q_in = self.Q0 / c.r0
        self.h_in = (self.q_in / self.m.U0) ** 0.4
        self.t_off = c.V / c.Q
        self.mass_in = 0.0
        self.mass_out = 0.0
        self.steps = 0
        self.h_max = np.zeros(c.n)

    # -- helpers ----------------------------------------------------------------------------
    def velocity(self, h: np.ndarray, q: np.ndarray) -> np.ndarray:
        wet = h > self.h_dry
        return np.where(wet, q / np.where(wet, h, 1.0), 0.0)

    def mass(self) -> float:
        return float(np.dot(self.area, self.h))

    def _inflow_on(self, t: float) -> bool:
        return self.source and t < self.t_off

    def _rhs(
        self, h: np.ndarray, q: np.ndarray, frozen: np.ndarray, inflow: bool
    ) -> tuple[np.ndarray, np.ndarray, float, float, float]:
        """Transport, hoop, gravity and viscous tendencies; returns also boundary mass fluxes."""
        gn, dr, e = self.gn, self.dr, self.edges
        u = self.velocity(h, q)
        hL, uL, hR, uR, sh = reconstruct(h, u, self.cfg.order, self.h_dry)
        fh, fq, smax = hll_flux(hL, uL, hR, uR, gn, self.h_dry)
        # faces between two cells at rest: no mass, central pressure (friction-held states)
        fh = np.where(frozen, 0.0, fh)
        fq = np.where(frozen, 0.25 * gn * (h[:-1] ** 2 + h[1:] ** 2), fq)
        Fh = np.empty(h.size + 1)
        Fq = np.empty(h.size + 1)
        Fh[1:-1], Fq[1:-1] = fh, fq
        if inflow:  # constant flux through the gate, depth from the outgoing characteristic
            hb = gate_depth(self.q_in, gn, float(h[0]), float(u[0]))
            Fh[0] = self.q_in
            Fq[0] = self.q_in * self.q_in / hb + 0.5 * gn * hb * hb
        else:  # closed gate: a wall
            Fh[0] = 0.0
            Fq[0] = 0.5 * gn * h[0] ** 2
        uo = max(float(u[-1]), 0.0)  # free outflow at the rim, no inflow
        Fh[-1] = h[-1] * uo
        Fq[-1] = h[-1] * uo * uo + 0.5 * gn * h[-1] ** 2
        self.face_flux = Fh  # mass flux per unit face length (read by the bidisperse model)
        rF_h = e * Fh
        rF_q = e * Fq
        dh = -(rF_h[1:] - rF_h[:-1]) / self.area
        dq = -(rF_q[1:] - rF_q[:-1]) / self.area
        dq += hoop(h, sh, gn, dr) / self.area  # ½g'h²/r, exact over the annulus
        if self.visc > 0:
            vf = np.zeros(h.size + 1)
            vf[1:-1] = viscous_face_flux(h, u, self.visc, dr)
            dq += (e[1:] * vf[1:] - e[:-1] * vf[:-1]) / self.area
            dq -= self.visc * h * np.sqrt(h) * u / self.rc**2  # hoop part of (5.74)
        speed = float(smax.max()) if smax.size else 0.0
        speed = max(speed, abs(float(u[0])) + np.sqrt(gn * max(self.h_in, float(h[0]))))
        return dh, dq, speed, float(Fh[0]), float(Fh[-1])

    def _friction(self, h: np.ndarray) -> FrictionLaw:
        """The basal friction law of the step on the depths ``h``: the material's."""
        return self.m

    def _source(
        self, h: np.ndarray, q: np.ndarray, was_static: np.ndarray, dt: float
    ) -> np.ndarray:
        """Gravity and basal friction over dt, backward Euler, solved exactly per cell.

        With a = ū* + Δt g' tan ζ, the dynamic law μ₁ + (μ₂ − μ₁) ū/(ū + u_s), u_s = βh√(g'h)/𝓛,
        turns ū = a − Δt g' μ_b(ū) into a quadratic with one positive root.  Below Fr = β the
        intermediate law (almost constant in ū) is applied with its value at the dynamic root.
        A cell at rest moves only if |a| exceeds Δt g' μ_start(h) (the static threshold), and a
        moving cell whose friction impulse exceeds |a| stops.
        """
        gn = self.gn
        m = self._friction(h)  # Material, or the mixture law (5.85) of the bidisperse model
        wet = h > self.h_dry
        hs = np.where(wet, h, 1.0)
        a = np.where(wet, q / hs, 0.0) + dt * gn * self.tan  # (5.74): tan ζ drives down-slope
        sgn = np.sign(a)
        A = np.abs(a)
        c = np.sqrt(gn * hs)
        us = m.beta * hs * c / m.L
        b = A - dt * gn * m.mu1
        B = us - b + dt * gn * (m.mu2 - m.mu1)
        disc = np.sqrt(B * B + 4.0 * np.maximum(b, 0.0) * us)
        # stable form of the positive root of u² + Bu − b u_s = 0
        u_dyn = np.where(b > 0, 2.0 * np.maximum(b, 0.0) * us / np.maximum(B + disc, 1e-300), 0.0)
        u_dyn = np.where((b > 0) & (B < 0), 0.5 * (disc - B), u_dyn)
        Fr = u_dyn / c
        mu_int = m.mu_basal(hs, np.minimum(Fr, m.beta * (1 - 1e-12)))
        u_int = np.clip(A - dt * gn * mu_int, 0.0, m.beta * c)
        u = np.where(Fr >= m.beta, u_dyn, u_int)
        held = was_static & (A <= dt * gn * m.mu_start(hs))  # static threshold
        u = np.where(held | ~wet, 0.0, u)
        return h * sgn * u

    def step(self, dt_max: float) -> float:
        """Advance one adaptive step of at most ``dt_max``; returns the step taken."""
        h0, q0 = self.h, self.q
        static = q0 == 0.0
        frozen = static[:-1] & static[1:]
        inflow = self._inflow_on(self.t)
        dh1, dq1, s, fin1, fout1 = self._rhs(h0, q0, frozen, inflow)
        dt = self._time_step(h0, s, inflow, dt_max)
        hs = np.maximum(h0 + dt * dh1, 0.0)
        qs = q0 + dt * dq1
        if self.cfg.order == 1:
            return self._commit(dt, hs, qs, static, fin1, fout1)
        dh2, dq2, _, fin2, fout2 = self._rhs(hs, qs, frozen, inflow)
        h1 = np.maximum(0.5 * (h0 + hs + dt * dh2), 0.0)
        q1 = 0.5 * (q0 + qs + dt * dq2)
        return self._commit(dt, h1, q1, static, 0.5 * (fin1 + fin2), 0.5 * (fout1 + fout2))

    def _time_step(self, h0: np.ndarray, speed: float, inflow: bool, dt_max: float) -> float:
        """The CFL step, the explicit viscous bound (5.74), ``dt_max`` and the gate closing."""
        dt = self.cfg.cfl * self.dr / max(speed, 1e-12)
        if self.visc > 0:
            hm = float(np.max(h0))
            if hm > 0:
                dt = min(dt, 0.4 * self.dr**2 / (self.visc * np.sqrt(hm)))
        dt = min(dt, dt_max)
        if inflow and self.t + dt > self.t_off:
            dt = max(self.t_off - self.t, 1e-12)
        return dt

    def _commit(
        self, dt: float, h1: np.ndarray, q1: np.ndarray, static: np.ndarray, fin: float,
        fout: float,
    ) -> float:  # fmt: skip
        """Book the boundary mass fluxes, apply the friction step and take the new state."""
        self.mass_in += dt * self.edges[0] * fin
        self.mass_out += dt * self.edges[-1] * fout
        self.q = self._source(h1, q1, static, dt)
        self.h = h1
        np.maximum(self.h_max, h1, out=self.h_max)
        self.t += dt
        self.steps += 1
        return dt

    def front(self) -> float:
        """Front position: the outermost radius where h crosses h_front (linear interpolation)."""
        hf = self.cfg.h_front
        wet = np.nonzero(self.h >= hf)[0]
        if wet.size == 0:
            return float(self.cfg.r0)
        i = int(wet[-1])
        if i == self.h.size - 1:
            return float(self.cfg.R)
        a, b = self.h[i], self.h[i + 1]
        return float(self.rc[i] + self.dr * (a - hf) / (a - b))

    def r_thin(self) -> float | None:
        """First radius (from the gate) where the layer has never been thicker than h_start."""
        hs = self.m.h_start
        above = self.h_max >= hs
        if not above.any():
            return float(self.cfg.r0)
        reached = self.h_max >= self.cfg.h_front
        i = int(np.argmin(above)) if not above.all() else self.h.size
        if i >= self.h.size or not reached[i]:
            return None  # the flow has not yet spread past the thick region
        if i == 0:
            return float(self.cfg.r0)
        a, b = self.h_max[i - 1], self.h_max[i]
        return float(self.rc[i - 1] + self.dr * (a - hs) / (a - b))

    def run(
        self,
        t_end: float | None = None,
        progress: Callable[[float], None] | None = None,
        cancel: Callable[[], bool] | None = None,
    ) -> ConeSimResult:
        """Advance to ``t_end`` (default config.t_end), storing snapshots every dt_out."""
        c = self.cfg
        T = c.t_end if t_end is None else float(t_end)
        m0 = self.mass()
        start = time.perf_counter()
        t_out = output_times(self.t, T, c.dt_out)
        H = np.empty((t_out.size, c.n))
        U = np.empty((t_out.size, c.n))
        rf = np.empty(t_out.size)
        H[0], U[0], rf[0] = self.h, self.velocity(self.h, self.q), self.front()
        cancelled = False
        k = 1
        while k < t_out.size:
            while self.t < t_out[k] - 1e-12:
                self.step(t_out[k] - self.t)
                if cancel is not None and self.steps % 50 == 0 and cancel():
                    cancelled = True
                    break
            if cancelled:
                break
            H[k], U[k], rf[k] = self.h, self.velocity(self.h, self.q), self.front()
            if progress is not None:
                progress(float(k) / (t_out.size - 1))
            k += 1
        t_out, H, U, rf = t_out[:k], H[:k], U[:k], rf[:k]
        speed = np.gradient(rf, t_out) if t_out.size > 1 else np.zeros_like(rf)
        mass = self.mass()
        inj = self.mass_in - self.mass_out
        scale = max(abs(m0 + self.mass_in), 1e-30)
        return ConeSimResult(
            c,
            self.rc.copy(),
            t_out,
            H,
            U,
            rf,
            speed,
            self.h_max.copy(),
            self.r_thin(),
            mass,
            self.mass_in,
            self.mass_out,
            abs(mass - m0 - inj) / scale,
            self.steps,
            time.perf_counter() - start,
            cancelled,
            float(np.min(H)),
        )


def simulate(
    Q: float,
    t_end: float,
    n: int = 400,
    material: Material | None = None,
    progress: Callable[[float], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    **kw: Any,
) -> ConeSimResult:
    """Run the gate-release experiment: flux Q (m³/s) for V/Q seconds, simulated to t_end (s)."""
    cfg = ConeSimConfig(
        Q=Q,
        t_end=t_end,
        n=n,
        material=table_a_material() if material is None else material,
        **kw,
    )
    return ConeSimulation(cfg).run(progress=progress, cancel=cancel)


def output_times(t0: float, t_end: float, dt_out: float) -> np.ndarray:
    """Snapshot times t0, t0 + dt_out, … and t_end (the count is bounded by the run's work
    estimate, which counts the snapshots; no float overflow for subnormal intervals)."""
    n_out = int(np.floor((t_end - t0) / dt_out + 1e-9))
    t_out = t0 + dt_out * np.arange(n_out + 1)
    if t_out[-1] < t_end - 1e-12:
        t_out = np.append(t_out, t_end)
    return t_out
