"""Fingering onset on a cone: seeded azimuthal modes in the (r, θ) model (§5.3.3, part 5).

Gajjar's thesis (part 5, §5.3.3 and §5.6) conjectures, after Malloggi *et al.* (2006), that the
spreading front becomes unstable to transverse perturbations once the flow has thinned below
h_start, and suggests testing it by seeding perturbations where h < h_start.  This module does
that numerically with the depth-averaged model (5.73)–(5.75) of
:class:`~segcore.cone.sim2d.ConeSimulation2D`:

1. the axisymmetric solver :class:`~segcore.cone.simulation.ConeSimulation` runs to the
   seeding time t_s (the flow is axisymmetric until then);
2. its state fills a periodic wedge of angle 2π/m (one wavelength of the azimuthal mode m, i.e.
   m fingers round the cone) and is multiplied by 1 + ε cos(2πθ m/2π), which keeps the mass;
3. the (r, θ) solver runs on for a window; the mode's amplitude in the front radius r_f(θ) and
   in the frontal volume ∫h dr (the last ``zone`` metres behind the mean front) is followed and
   its growth rate σ = d ln A/dt fitted by least squares.

The seeding thickness h_f is the axisymmetric layer's largest thickness within ``zone`` (40 mm,
about the length of the simulated front's tapering nose) behind the front; the
hypothesis predicts σ ≤ 0 while h_f > h_start and σ > 0 once h_f < h_start.  Which of the two
the model does is a result (see docs/cone.md), not an assumption: nothing here forces growth.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..params import FINGERING_T_SEED, FINGERING_WINDOW, PROBLEMS
from .sim2d import Cancelled, Cone2DResult, ConeSimulation2D, front_radii
from .simulation import ConeSimConfig, ConeSimulation

__all__ = [
    "MAX_WORK_2D",
    "FingeringJob",
    "FingeringScan",
    "SeedRun",
    "work_estimate_2d",
    "seeded_growth",
    "onset_scan",
    "onset_radius",
    "fingers_fit",
    "mode_amplitude",
]

#: fig. 5.11: number of fingers ≈ 0.970 per cm³/s · Q + 31.8 (9.7e5 m⁻³ s · Q + 31.8).
FINGERS_SLOPE_PER_CM3S = 0.970
FINGERS_OFFSET = 31.8


def fingers_fit(Q_cm3s: np.ndarray | float) -> np.ndarray:
    """The linear fit of fig. 5.11 quoted by the thesis: 0.970 Q + 31.8 (Q in cm³/s)."""
    return FINGERS_SLOPE_PER_CM3S * np.asarray(Q_cm3s, dtype=float) + FINGERS_OFFSET


@dataclass(frozen=True)
class SeedRun:
    """A seeded run: amplitudes after the seed and their fitted growth rates (SI)."""

    Q: float
    mode: int
    t_seed: float
    r_front: float  # mean front radius at the seed (m)
    h_front: float  # largest θ-mean thickness in the frontal zone at the seed (m)
    h_start: float
    t: np.ndarray  # times after the seed (s)
    amp_front: np.ndarray  # relative amplitude of the mode in r_f(θ)
    amp_volume: np.ndarray  # relative amplitude of the mode in the frontal ∫h dr
    growth_front: float  # σ of amp_front (1/s)
    growth_volume: float  # σ of amp_volume (1/s)
    mass_error: float
    steps: int

    @property
    def thin(self) -> bool:
        """Was the front thinner than h_start when seeded?"""
        return self.h_front < self.h_start


def mode_amplitude(values: np.ndarray) -> np.ndarray:
    """Relative amplitude of the first Fourier mode along the last axis (one wavelength)."""
    n = values.shape[-1]
    ph = 2.0 * np.pi * (np.arange(n) + 0.5) / n
    c = values @ np.cos(ph) * 2.0 / n
    s = values @ np.sin(ph) * 2.0 / n
    mean = np.abs(values.mean(axis=-1))
    return np.hypot(c, s) / np.maximum(mean, 1e-300)


def _frontal_volume(res: Cone2DResult, rf_mean: np.ndarray, zone: float) -> np.ndarray:
    """∫h dr over [r̄_f − zone, R] per θ-row and snapshot (the frontal volume per radian)."""
    sel = res.r[None, :] >= (rf_mean[:, None] - zone)
    return np.einsum("tjr,tr->tj", res.h, sel.astype(float)) * (res.r[1] - res.r[0])


def _growth(t: np.ndarray, amp: np.ndarray) -> float:
    """Least-squares slope of ln amp against t (1/s)."""
    ok = amp > 0
    if ok.sum() < 2:
        return 0.0
    return float(np.polyfit(t[ok], np.log(amp[ok]), 1)[0])


def seeded_growth(
    config: ConeSimConfig,
    t_seed: float,
    window: float = 1.0,
    mode: int = 44,
    amp: float = 0.05,
    n_theta: int = 8,
    zone: float = 0.04,
    n_out: int = 6,
    cancel: Callable[[], bool] | None = None,
) -> SeedRun:
    """Seed mode ``mode`` with relative amplitude ``amp`` at ``t_seed`` and follow it.

    ``config`` sets Q, the grid and the material (its t_end is ignored); the run costs one
    axisymmetric run to t_seed plus an (r, θ) run of ``window`` seconds on n × n_theta cells.
    """
    prob = PROBLEMS["cone-fingering"]
    mode = prob["mode"].check(mode)
    amp = prob["amp"].check(amp)
    n_theta = prob["n_theta"].check(n_theta)
    t_seed = FINGERING_T_SEED.check(t_seed)
    window = FINGERING_WINDOW.check(window)
    cfg = replace(config, t_end=t_seed, dt_out=t_seed)
    one = ConeSimulation(cfg)
    if one.run(cancel=cancel).cancelled:
        raise Cancelled
    m = cfg.material
    two = ConeSimulation2D(cfg, n_theta=n_theta, wedge=2.0 * np.pi / mode)
    ph = 2.0 * np.pi * (np.arange(n_theta) + 0.5) / n_theta
    f = (1.0 + amp * np.cos(ph))[:, None]  # Σ cos = 0: the seed keeps the mass
    two.h = one.h[None, :] * f
    two.qr = one.q[None, :] * f
    two.qt = np.zeros_like(two.h)
    two.t = one.t
    res = two.run(one.t + window, window / n_out, cancel)
    rf = front_radii(res, cfg.h_front)
    rbar = rf.mean(axis=-1)
    vol = _frontal_volume(res, rbar, zone)
    hbar = one.h
    r_f0 = one.front()
    hz = hbar[one.rc >= r_f0 - zone]
    tt = res.t - res.t[0]
    a_f, a_v = mode_amplitude(rf), mode_amplitude(vol)
    return SeedRun(
        cfg.Q, mode, t_seed, r_f0, float(np.max(hz)) if hz.size else 0.0, m.h_start, tt,
        a_f, a_v, _growth(tt[1:], a_f[1:]), _growth(tt[1:], a_v[1:]), res.mass_error,
        res.steps,
    )  # fmt: skip


def onset_scan(
    config: ConeSimConfig, t_seeds: tuple[float, ...] | np.ndarray, **kw: Any
) -> list[SeedRun]:
    """:func:`seeded_growth` at several seeding times (the front at several radii)."""
    return [seeded_growth(config, float(ts), **kw) for ts in t_seeds]


def onset_radius(runs: list[SeedRun], which: str = "volume") -> float | None:
    """The first seeding radius beyond which the seeded mode grows (σ > 0), else None.

    Linear interpolation of σ between the last decaying and the first growing seed (in r_f).
    """
    rs = np.array([r.r_front for r in runs])
    sig = np.array([r.growth_volume if which == "volume" else r.growth_front for r in runs])
    order = np.argsort(rs)
    rs, sig = rs[order], sig[order]
    grow = np.nonzero(sig > 0)[0]
    if grow.size == 0:
        return None
    i = int(grow[0])
    if i == 0:
        return float(rs[0])
    return float(rs[i - 1] + (rs[i] - rs[i - 1]) * (-sig[i - 1]) / (sig[i] - sig[i - 1]))


#: Largest accepted number of (r, θ) cell-steps of one scan (all its seeds together).
MAX_WORK_2D = 4.0e7


def work_estimate_2d(config: ConeSimConfig, window: float, n_theta: int, mode: int) -> int:
    """Estimated (r, θ) cell-steps of one seeded run, before it starts.

    The step is bounded by the CFL limit of the gate state's speed ū + 2c on the smallest
    cell (the azimuthal one at the gate, r₀ cos ζ Δθ) and by the explicit viscous limit there.
    """
    m = config.material
    dr = (config.R - config.r0) / config.n
    dx = min(dr, config.r0 * np.cos(m.zeta) * 2.0 * np.pi / mode / n_theta)
    q_in = config.Q / (2.0 * np.pi * config.r0)
    h_in = (q_in / m.U0) ** 0.4
    speed = q_in / h_in + 2.0 * np.sqrt(m.g_normal * h_in)
    dt = config.cfl * dx / speed
    if config.viscous:
        dt = min(dt, 0.2 * dx * dx / (m.viscosity * np.sqrt(h_in)))
    return int(np.ceil(window / dt) + 1) * config.n * n_theta


@dataclass(frozen=True)
class FingeringScan:
    """Seeded runs at several seeding times, and the onset they show (SI)."""

    job: FingeringJob
    runs: tuple[SeedRun, ...]
    onset: float | None  # first seeding radius with σ > 0 (frontal volume), or None
    r_thin: float | None  # where the axisymmetric layer first stays below h_start
    work: int
    cancelled: bool = False


@dataclass(frozen=True)
class FingeringJob:
    """A background job: :func:`onset_scan` of one mode at several seeding times."""

    config: ConeSimConfig
    t_seeds: tuple[float, ...]
    mode: int = 44
    amp: float = 0.05
    n_theta: int = 8
    window: float = 1.0

    def __post_init__(self) -> None:
        if not (1 <= len(self.t_seeds) <= 12):
            raise ValueError(f"t_seeds must hold 1 to 12 times, got {len(self.t_seeds)}")
        work = self.work()
        if work > MAX_WORK_2D:
            raise ValueError(
                f"n_theta × n × window too large: about {work:.3g} cell-steps "
                f"(limit {MAX_WORK_2D:.0e}); lower n, n_theta or the window"
            )

    def work(self) -> int:
        one = work_estimate_2d(self.config, self.window, self.n_theta, self.mode)
        return one * len(self.t_seeds)

    def run_job(
        self,
        progress: Callable[[float], None] | None = None,
        cancel: Callable[[], bool] | None = None,
    ) -> FingeringScan:
        """Run the seeds one after another (``cancel`` is polled every 20 steps)."""
        runs: list[SeedRun] = []
        for i, ts in enumerate(self.t_seeds):
            try:
                runs.append(
                    seeded_growth(
                        self.config, ts, self.window, self.mode, self.amp, self.n_theta,
                        cancel=cancel,
                    )
                )  # fmt: skip
            except Cancelled:
                return FingeringScan(self, tuple(runs), None, None, self.work(), True)
            if progress is not None:
                progress((i + 1) / len(self.t_seeds))
        t_end = max(self.t_seeds)
        one = ConeSimulation(replace(self.config, t_end=t_end, dt_out=t_end))
        one.run()
        return FingeringScan(self, tuple(runs), onset_radius(runs), one.r_thin(), self.work())
