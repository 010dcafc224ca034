"""Bidisperse spreading on a cone: (5.84)–(5.85), part 5 of Gajjar's thesis (§5.5).

The thesis proposes, as future work, to couple the depth-averaged mass and momentum equations
(5.73)–(5.75) with the large-particle transport equation (5.84) of Gray & Kokelaar (2010)
through the concentration-averaged friction (5.85).  This module does it for the axisymmetric
case, reusing :class:`~segcore.cone.simulation.ConeSimulation`:

* η = φ̄h is the depth-integrated small-particle volume (5.80).  With the inversely graded
  layer (5.79) and the linear velocity profile (5.81) its radial flux is, (5.82),
  ū_r η − (1 − α)(1 − η/h) ū_r η = q w(φ̄),  w(φ̄) = φ̄ (α + (1 − α) φ̄) ≤ φ̄,
  so the small grains (at the base) travel slower than the bulk and the large ones (on top)
  faster: large grains accumulate at the front.
* (5.85), μ = μ^l (1 − φ̄) + μ^s φ̄, is applied to each coefficient of the friction law:
  tan ζᵢ = tan ζᵢ^l (1 − φ̄) + tan ζᵢ^s φ̄ (i = 1, 2, 3, with β and 𝓛 shared), so every
  regime of the Pouliquen–Forterre law is the φ̄-average of the two phases' laws.  The small
  phase is Table A's glass beads; the large phase has its three angles raised by Δζ ≥ 0.

Numerics: the mass flux of every face is the HLL flux of the monodisperse solver; the small
phase carries the fraction w(φ̄_up) of it, upwinded, blended towards the passive fraction φ̄_up
wherever the large phase's outflow from a cell would exceed its content, so that
0 ≤ η ≤ h (each phase's outflow is at most its content).  The gate supplies small grains at
the fraction φ₀ of the mixture flux.  With Δζ = 0 the h, q updates are those of the
monodisperse solver (the concentration is then a passive field).  Work is bounded: the number
of steps is estimated before the run (:func:`work_estimate`) and a run beyond
:data:`MAX_WORK` cell-steps is refused; the run also stops at twice the estimate.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..params import PROBLEMS
from .material import Material
from .simulation import ConeSimConfig, ConeSimulation, FrictionLaw, output_times

__all__ = [
    "MAX_WORK",
    "BidisperseConfig",
    "BidisperseResult",
    "BidisperseSimulation",
    "MixedFriction",
    "small_flux_fraction",
    "steady_concentration",
    "work_estimate",
    "simulate_bidisperse",
]

#: Largest accepted number of cell-steps (cells × estimated steps) of one run.
MAX_WORK = 2.0e8


def small_flux_fraction(phi: np.ndarray | float, alpha: float) -> np.ndarray:
    """w(φ̄) = φ̄(α + (1 − α)φ̄): the small grains' share of the mass flux, (5.82)."""
    phi = np.asarray(phi, dtype=float)
    return phi * (alpha + (1.0 - alpha) * phi)


def steady_concentration(phi0: float, alpha: float) -> float:
    """φ̄ of a steady region fed at the flux fraction φ₀: the root in [0, 1] of w(φ̄) = φ₀.

    In a steady flow r q and r q w(φ̄) are both constant ((5.58) and (5.84) with ∂_t = 0), so
    the depth-averaged concentration behind the front satisfies w(φ̄) = φ₀ exactly.
    """
    if alpha >= 1.0:
        return float(phi0)
    a = 1.0 - alpha
    return float((-alpha + np.sqrt(alpha * alpha + 4.0 * a * phi0)) / (2.0 * a))


class MixedFriction:
    """The friction law (5.85): each tan ζᵢ averaged with the small-particle fraction φ̄.

    Offers the attributes and methods of :class:`Material` that the implicit friction step of
    :class:`ConeSimulation` reads (``mu1``, ``mu2``, ``mu3``, ``beta``, ``L``, ``mu_basal``,
    ``mu_start``), with per-cell arrays for the coefficients.
    """

    def __init__(self, small: Material, large: Material, phi: np.ndarray) -> None:
        self.beta, self.L, self.kappa = small.beta, small.L, small.kappa
        # μ = μ^l + φ̄(μ^s − μ^l): exactly μ^l = μ^s when the phases are equal
        self.mu1 = large.mu1 + phi * (small.mu1 - large.mu1)
        self.mu2 = large.mu2 + phi * (small.mu2 - large.mu2)
        self.mu3 = large.mu3 + phi * (small.mu3 - large.mu3)

    def mu_stop(self, h: np.ndarray) -> np.ndarray:
        return self.mu1 + (self.mu2 - self.mu1) / (1.0 + np.maximum(h, 0.0) / self.L)

    def mu_start(self, h: np.ndarray) -> np.ndarray:
        return self.mu3 + (self.mu2 - self.mu1) / (1.0 + np.maximum(h, 0.0) / self.L)

    def mu_basal(self, h: np.ndarray, Fr: np.ndarray) -> np.ndarray:
        """The intermediate regime (Fr < β) of :meth:`Material.mu_basal`, per cell."""
        h = np.maximum(np.asarray(h, dtype=float), 0.0)
        Fr = np.abs(np.asarray(Fr, dtype=float))
        Frs = np.maximum(Fr, self.beta)
        dyn = self.mu1 + (self.mu2 - self.mu1) * Frs / (Frs + self.beta * h / self.L)
        ratio = np.minimum(Fr / self.beta, 1.0)
        w = np.where(ratio > 0, np.power(np.maximum(ratio, 1e-300), self.kappa), 0.0)
        mst = self.mu_start(h)
        return np.where(Fr >= self.beta, dyn, w * (self.mu_stop(h) - mst) + mst)


@dataclass(frozen=True)
class BidisperseConfig:
    """One bidisperse run: the monodisperse configuration plus the mixture (SI, radians).

    Parameters
    ----------
    base : ConeSimConfig
        Flux, time, grid and the small phase's material (Table A by default).
    phi0 : float
        Small-particle fraction of the gate flux, in [0, 1] (§5.5: 0.7).
    alpha : float
        Shear parameter of the linear profile (5.81), in [0, 1): 0 simple shear, → 1 plug.
    dzeta : float
        Excess of the large phase's angles ζ₁, ζ₂, ζ₃ over the small phase's (radians, ≥ 0).
    """

    base: ConeSimConfig
    phi0: float = 0.7
    alpha: float = 0.0
    dzeta: float = field(default=float(np.radians(2.0)))

    def __post_init__(self) -> None:
        prob = PROBLEMS["cone-bidisperse"]
        prob["phi0"].check(self.phi0)
        prob["alpha"].check(self.alpha)
        prob["dzeta"].check(float(np.degrees(self.dzeta)))
        self.large_material()  # raises if the large phase's angles leave their ranges

    def run_job(
        self,
        progress: Callable[[float], None] | None = None,
        cancel: Callable[[], bool] | None = None,
    ) -> BidisperseResult:
        """Run this configuration (the background-job interface of the explorer)."""
        return BidisperseSimulation(self).run_bidisperse(progress, cancel)

    def large_material(self) -> Material:
        """The large phase: the small phase's ζ₁, ζ₂, ζ₃ raised by Δζ (so μ^l > μ^s)."""
        m = self.base.material
        try:
            return m.with_(
                zeta1=m.zeta1 + self.dzeta, zeta2=m.zeta2 + self.dzeta, zeta3=m.zeta3 + self.dzeta
            )
        except ValueError as exc:
            raise ValueError(f"dzeta too large for this slope: {exc}") from None


def work_estimate(config: BidisperseConfig) -> tuple[int, int]:
    """(cells, steps) of a run, estimated before it starts from the gate state.

    The step is bounded by the CFL limit for the speed ū + 2c of the gate's Bagnold state (the
    dry-front speed of the HLL flux, the largest the flow reaches near the gate) and by the
    explicit viscous limit at that depth.
    """
    c = config.base
    m = c.material
    dr = (c.R - c.r0) / c.n
    q_in = c.Q / (2.0 * np.pi * c.r0)
    h_in = (q_in / m.U0) ** 0.4
    u_in = q_in / h_in
    speed = u_in + 2.0 * np.sqrt(m.g_normal * h_in)
    dt = c.cfl * dr / speed
    if c.viscous:
        dt = min(dt, 0.4 * dr * dr / (m.viscosity * np.sqrt(h_in)))
    return c.n, int(np.ceil(c.t_end / dt)) + 1


@dataclass
class BidisperseResult:
    """Snapshots of a bidisperse run (SI); phi is φ̄ (NaN where the cone is bare)."""

    config: BidisperseConfig
    r: np.ndarray
    t: np.ndarray
    h: np.ndarray  # (nt, n)
    u: np.ndarray
    phi: np.ndarray
    r_front: np.ndarray  # (nt,)
    phi_front: np.ndarray  # φ̄ of the outermost cell thicker than h_front (nt,)
    phi_source: np.ndarray  # φ̄ of the first cell (nt,)
    mu_front: np.ndarray  # tan ζ₁ of the mixture (5.85) at the front (nt,)
    mu_source: np.ndarray
    mass_error_small: float
    mass_error_large: float
    mass_error: float
    steps: int
    work: tuple[int, int]
    runtime_s: float
    cancelled: bool = False


class BidisperseSimulation(ConeSimulation):
    """The axisymmetric solver with the small-particle volume η = φ̄h advected by (5.84)."""

    def __init__(self, config: BidisperseConfig) -> None:
        cells, steps = work_estimate(config)
        if cells * steps > MAX_WORK:
            tmax = config.base.t_end * MAX_WORK / (cells * steps)
            raise ValueError(
                f"t_end must be ≤ {tmax:.3g} s for n = {cells} cells (about {steps} steps "
                f"estimated; limit {MAX_WORK:.0e} cell-steps)"
            )
        super().__init__(config.base)
        self.bcfg = config
        self.work = (cells, steps)
        self.small_m, self.large_m = config.base.material, config.large_material()
        self.eta = np.zeros(config.base.n)
        self.small_in = self.small_out = 0.0

    def phi(self, h: np.ndarray | None = None, eta: np.ndarray | None = None) -> np.ndarray:
        """φ̄ = η/h on wet cells (1 on bare ones, where it is irrelevant)."""
        h = self.h if h is None else h
        eta = self.eta if eta is None else eta
        wet = h > self.h_dry
        return np.where(wet, np.clip(eta / np.where(wet, h, 1.0), 0.0, 1.0), 1.0)

    def _eta_rhs(self, h: np.ndarray, eta: np.ndarray, dt: float, inflow: bool):
        """−(1/r)∂_r(r q w(φ̄)) of (5.84) from the last mass fluxes; also the gate/rim fluxes."""
        Fh, e, a = self.face_flux, self.edges, self.bcfg.alpha
        phi = self.phi(h, eta)
        n = h.size
        up = np.empty(n + 1, dtype=int)  # upwind cell of every face (gate face: cell 0)
        up[1:-1] = np.where(Fh[1:-1] >= 0.0, np.arange(n - 1), np.arange(1, n))
        up[0], up[-1] = 0, n - 1
        rF = e * Fh
        out = dt * (np.maximum(rF[1:], 0.0) + np.maximum(-rF[:-1], 0.0))  # outflow per cell
        cap = h * self.area
        seg = (1.0 - a) * phi
        ok = (out > 0) & (seg > 0)
        theta = np.ones(n)
        theta[ok] = np.clip((cap[ok] / out[ok] - 1.0) / seg[ok], 0.0, 1.0)
        pu = phi[up]
        w = pu + theta[up] * (small_flux_fraction(pu, a) - pu)  # ∈ [w(φ̄), φ̄]
        Fe = Fh * w
        Fe[0] = self.bcfg.phi0 * Fh[0] if inflow else 0.0
        rFe = e * Fe
        return -(rFe[1:] - rFe[:-1]) / self.area, float(Fe[0]), float(Fe[-1])

    def _friction(self, h: np.ndarray) -> FrictionLaw:
        """The mixture law (5.85) with φ̄ of the new η on the depths ``h``."""
        return MixedFriction(self.small_m, self.large_m, self.phi(h, self._eta_new))

    def step(self, dt_max: float) -> float:
        """One Heun step of (h, q) (as the monodisperse solver) and of η, then friction."""
        h0, q0, eta0 = self.h, self.q, self.eta
        static = q0 == 0.0
        frozen = static[:-1] & static[1:]
        inflow = self._inflow_on(self.t)
        dh1, dq1, s, fin1, fout1 = self._rhs(h0, q0, frozen, inflow)
        dt = self._time_step(h0, s, inflow, dt_max)
        de1, ein1, eout1 = self._eta_rhs(h0, eta0, dt, inflow)
        hs = np.maximum(h0 + dt * dh1, 0.0)
        qs = q0 + dt * dq1
        es = np.clip(eta0 + dt * de1, 0.0, hs)
        if self.cfg.order == 1:
            h1, q1, eta1 = hs, qs, es
            fin, fout, ein, eout = fin1, fout1, ein1, eout1
        else:
            dh2, dq2, _, fin2, fout2 = self._rhs(hs, qs, frozen, inflow)
            de2, ein2, eout2 = self._eta_rhs(hs, es, dt, inflow)
            h1 = np.maximum(0.5 * (h0 + hs + dt * dh2), 0.0)
            q1 = 0.5 * (q0 + qs + dt * dq2)
            eta1 = np.clip(0.5 * (eta0 + es + dt * de2), 0.0, h1)
            fin, fout = 0.5 * (fin1 + fin2), 0.5 * (fout1 + fout2)
            ein, eout = 0.5 * (ein1 + ein2), 0.5 * (eout1 + eout2)
        self.small_in += dt * self.edges[0] * ein
        self.small_out += dt * self.edges[-1] * eout
        self._eta_new = self.eta = eta1  # the friction step mixes with the new η (5.85)
        return self._commit(dt, h1, q1, static, fin, fout)

    def small_mass(self) -> float:
        return float(np.dot(self.area, self.eta))

    def run_bidisperse(
        self,
        progress: Callable[[float], None] | None = None,
        cancel: Callable[[], bool] | None = None,
    ) -> BidisperseResult:
        """Advance to t_end, storing snapshots every dt_out (bounded: ≤ 2× the estimate)."""
        c = self.cfg
        start = time.perf_counter()
        m0, s0 = self.mass(), self.small_mass()
        limit = 2 * self.work[1]
        t_out = output_times(0.0, c.t_end, c.dt_out)
        snaps: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []
        cancelled = False
        for k, tk in enumerate(t_out):
            while self.t < tk - 1e-12 and not cancelled:
                self.step(tk - self.t)
                if self.steps >= limit or (
                    cancel is not None and self.steps % 50 == 0 and cancel()
                ):
                    cancelled = True
            if cancelled:
                break
            snaps.append((self.t, self.h.copy(), self.velocity(self.h, self.q), self.eta.copy()))
            if progress is not None:
                progress((k + 1) / t_out.size)
        return self._result(snaps, m0, s0, start, cancelled)

    def _result(self, snaps, m0: float, s0: float, start: float, cancelled: bool):
        t = np.array([s[0] for s in snaps])
        H = np.array([s[1] for s in snaps])
        U = np.array([s[2] for s in snaps])
        E = np.array([s[3] for s in snaps])
        wet = H > self.h_dry
        phi = np.where(wet, E / np.where(wet, H, 1.0), np.nan)
        idx = [_front_index(hk, self.cfg.h_front) for hk in H]
        pf = np.array([phi[k, i] for k, i in enumerate(idx)])
        mix = lambda p: self.large_m.mu1 + p * (self.small_m.mu1 - self.large_m.mu1)  # noqa: E731
        small, total = self.small_mass(), self.mass()
        s_in = self.small_in - self.small_out
        t_in = self.mass_in - self.mass_out
        scale = max(m0 + self.mass_in, 1e-30)
        err_s = abs(small - s0 - s_in) / scale
        err_l = abs((total - small) - (m0 - s0) - (t_in - s_in)) / scale
        rf = np.array([_front_radius(self.rc, self.dr, hk, self.cfg.h_front) for hk in H])
        return BidisperseResult(
            self.bcfg, self.rc.copy(), t, H, U, phi, rf, pf, phi[:, 0], mix(pf), mix(phi[:, 0]),
            err_s, err_l, abs(total - m0 - t_in) / scale, self.steps, self.work,
            time.perf_counter() - start, cancelled,
        )  # fmt: skip


def _front_index(h: np.ndarray, h_front: float) -> int:
    wet = np.nonzero(h >= h_front)[0]
    return int(wet[-1]) if wet.size else 0


def _front_radius(rc: np.ndarray, dr: float, h: np.ndarray, hf: float) -> float:
    """The outermost radius where h crosses h_front (as :meth:`ConeSimulation.front`)."""
    i = _front_index(h, hf)
    if h[i] < hf:
        return float(rc[0] - 0.5 * dr)
    if i == h.size - 1:
        return float(rc[-1] + 0.5 * dr)
    return float(rc[i] + dr * (h[i] - hf) / (h[i] - h[i + 1]))


def simulate_bidisperse(
    Q: float,
    t_end: float,
    n: int = 160,
    phi0: float = 0.7,
    alpha: float = 0.0,
    dzeta_deg: float = 2.0,
    progress: Callable[[float], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    **kw: Any,
) -> BidisperseResult:
    """Run the gate-release experiment with a mixture (Q in m³/s, t_end in s)."""
    base = ConeSimConfig(Q=Q, t_end=t_end, n=n, **kw)
    cfg = BidisperseConfig(base, phi0, alpha, float(np.radians(dzeta_deg)))
    return BidisperseSimulation(cfg).run_bidisperse(progress, cancel)
