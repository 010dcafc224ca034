"""``segcore cone-fit``, ``segcore cone`` and ``segcore cone-sim``: spreading on a cone (part 5).

* ``cone-fit`` — least-squares fits of Tables B and C, h_crit (erratum 1), h_stop, h_start;
* ``cone`` — the steady axisymmetric theory (5.59)–(5.63) at given radii;
* ``cone-sim`` — the time-dependent axisymmetric depth-averaged model of §5.4;
* ``cone-bidisperse`` — the same with a mixture, (5.84)–(5.85);
* ``cone-fingering`` — growth rates of seeded azimuthal modes (§5.3.3).

Units on the command line: flux in cm³/s, lengths in mm, angles in degrees, time in s.
"""

from __future__ import annotations

import argparse
import os
from typing import Any

import numpy as np

from ..budget import CONE_STEP_COST, check_work, estimate_cone_sim, estimate_points
from ..cone.fits import cone_fit
from ..cone.material import Material, table_a_material
from ..cone.simulation import GATE_RADIUS, ConeSimConfig, ConeSimulation
from ..cone.steady import METRICS, SteadyCone, check_flux
from ..params import FINGERING_T_SEED, FINGERING_WINDOW, PARAMETERS
from . import add_max_work, add_param, emit

_DEFAULT_R_MM = [50.0, 100.0, 150.0, 200.0, 300.0, 400.0]


def _material_options(p: argparse.ArgumentParser) -> None:
    a = table_a_material()
    g = p.add_argument_group("material (defaults: Table A, part 5)")
    add_param(g, "zeta", default=float(np.degrees(a.zeta)), help="inclination ζ (deg), in (0, 90)")
    add_param(g, "zeta1", default=float(np.degrees(a.zeta1)), help="ζ₁ (deg), in (0, 90)")
    add_param(g, "zeta2", default=float(np.degrees(a.zeta2)), help="ζ₂ (deg), in (0, 90)")
    add_param(g, "zeta3", default=float(np.degrees(a.zeta3)), help="ζ₃ (deg), in (0, 90)")
    add_param(g, "L", default=a.L * 1e3, help="length scale 𝓛 (mm), in [0.001, 10000]")
    add_param(g, "d", default=a.d * 1e3, help="grain size (mm), in [0.001, 100]")
    add_param(g, "cone_beta", "--beta", dest="beta", default=a.beta, help="β, in [0.001, 10]")
    add_param(g, "nu", default=a.nu, help="solids volume fraction ν, in (0, 1]")
    g.add_argument(
        "--metric",
        choices=METRICS,
        default="thesis",
        help="thesis: (5.58) as printed (r = plan radius); cone: slant r with M = r cos ζ",
    )


def _material(args: argparse.Namespace) -> Material:
    m = Material.from_degrees(
        args.zeta, args.zeta1, args.zeta2, args.zeta3, args.L, args.d, args.beta, args.nu
    )
    for name in ("h_stop", "h_start", "U0"):  # a material whose law has no finite scales
        v = getattr(m, name)
        if not (np.isfinite(v) and v > 0):
            raise ValueError(
                f"the material (--zeta, --zeta1..3, --L, --d, --beta, --nu) gives {name} = {v:g}: "
                "it must be finite and > 0"
            )
    return m


def _flux(args: argparse.Namespace) -> float:
    return check_flux(args.Q * 1e-6)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("cone-fit", help="fits of the cone experiments (Tables B, C)")
    p.add_argument("--data", default=None, help="Table B CSV file or a directory of the tables")
    add_param(p, "level", help="confidence level in (0, 1)")
    _material_options(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run_fit)

    p = sub.add_parser("cone", help="steady axisymmetric spreading on a cone (§5.3)")
    add_param(p, "Q", required=True, help="volume flux (cm³/s), in [0.001, 1e5]")
    add_param(p, "radius", "--r", dest="r", nargs="+", default=None,
              help="radii from the apex (mm), each in [0.001, 1e5]")  # fmt: skip
    add_param(p, "h_crit", "--h-crit", dest="h_crit", default=None,
              help="critical height (mm), in [1e-4, 1000]; default: the fit")  # fmt: skip
    _material_options(p)
    add_max_work(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run_steady)

    p = sub.add_parser("cone-sim", help="time-dependent axisymmetric depth-averaged model (§5.4)")
    add_param(p, "Q", required=True, help="volume flux (cm³/s), in [0.001, 1e5]")
    add_param(p, "t_cone", "--t", dest="t", required=True, help="simulated time (s), in (0, 1e4]")
    add_param(p, PARAMETERS["n"].replace(default=200, bounds=(20, 200_000)),
              help="number of cells, in [20, 200000]")  # fmt: skip
    add_param(p, "r0", default=GATE_RADIUS * 1e3, help="gate radius (mm), in [0.01, 1e4]")
    add_param(p, "V", default=500.0, help="hopper volume (cm³), in [0.001, 1e7]")
    p.add_argument("--order", type=int, default=2, choices=(1, 2))
    add_param(p, "dt_out", "--dt-out", dest="dt_out", default=0.5,
              help="snapshot interval (s), in [1e-4, 1e4]")  # fmt: skip
    _material_options(p)
    add_max_work(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run_sim)
    register_open(sub)


def run_fit(args: argparse.Namespace) -> int:
    if args.data is not None and not os.path.exists(args.data):
        raise ValueError(f"--data: no such file or directory: {args.data!r}")
    fit = cone_fit(args.data, _material(args), args.level, args.metric)
    d = fit.to_dict()
    lines = [
        f"r_crit = k Q + e: k = {d['k_mm_per_cm3s']:.4g} mm/(cm³/s) "
        f"[{d['k_ci_mm_per_cm3s'][0]:.3g}, {d['k_ci_mm_per_cm3s'][1]:.3g}], "
        f"e = {d['e_mm']:.4g} mm [{d['e_ci_mm'][0]:.3g}, {d['e_ci_mm'][1]:.3g}]",
        f"h_crit = (2πkU₀)^(-2/5) = {d['h_crit_mm']:.4g} mm; "
        f"h_stop = {d['h_stop_mm']:.4g} mm, h_start = {d['h_start_mm']:.4g} mm",
        f"steady-theory slope 1/(2πU₀h_start^(5/2)) = {d['theory_slope_mm_per_cm3s']:.4g} mm/(cm³/s)",
        f"fingers = {d['fingers_slope_per_cm3s']:.4g} Q + {d['fingers_offset']:.4g}",
        f"finger width {d['width_mean_mm']:.3g} ± {d['width_pooled_std_mm']:.3g} mm (Table C)",
    ]
    emit(args, d, "\n".join(lines))
    return 0


def run_steady(args: argparse.Namespace) -> int:
    Q = _flux(args)
    m = _material(args)
    r_mm = np.asarray(_DEFAULT_R_MM if args.r is None else args.r, dtype=float)
    check_work(estimate_points(r_mm.size), "r", args.max_work)
    if args.h_crit is None:
        hc = cone_fit(None, m, metric=args.metric).h_crit
    else:
        hc = args.h_crit * 1e-3
    s = SteadyCone(Q, m, args.metric)
    pr = s.profiles(r_mm * 1e-3)
    d = {
        "Q_cm3s": args.Q,
        "r_mm": r_mm.tolist(),
        "h_mm": (pr["h"] * 1e3).tolist(),
        "u_mm_s": (pr["u"] * 1e3).tolist(),
        "Fr": pr["Fr"].tolist(),
        "h_crit_mm": hc * 1e3,
        "r_crit_mm": s.r_crit(hc) * 1e3,
        "r_crit_h_start_mm": s.r_crit() * 1e3,
        "r_stop_mm": s.r_stop() * 1e3,
        "U0_SI": m.U0,
        "h_stop_mm": m.h_stop * 1e3,
        "h_start_mm": m.h_start * 1e3,
    }
    rows = [
        f"r = {r:8.1f} mm: h = {h:.4g} mm, u = {u:.4g} mm/s, Fr = {f:.3g}"
        for r, h, u, f in zip(d["r_mm"], d["h_mm"], d["u_mm_s"], d["Fr"], strict=True)
    ]
    rows.append(f"r_crit = {d['r_crit_mm']:.4g} mm (h_crit = {d['h_crit_mm']:.4g} mm)")
    emit(args, d, "\n".join(rows))
    return 0


def check_sim_budget(sim: ConeSimulation, max_work: float) -> float:
    """The estimated step count of ``sim`` (its work checked against ``max_work``).

    The wave speed is bounded by four times that of the inflow state at the gate, |u| +
    √(g h cos ζ) with the Bagnold depth h_in of (5.56)+(5.58), and the viscous step by
    the depth 2 h_in (see :func:`segcore.budget.estimate_cone_sim`).
    """
    c = sim.cfg
    h = float(sim.h_in)
    speed = 4.0 * (sim.q_in / h + np.sqrt(sim.gn * h))
    if sim.visc > 0:  # the viscous limit 0.4 Δr²/(ν √h) as an equivalent speed
        speed = max(speed, sim.visc * np.sqrt(2.0 * h) / (0.4 * sim.dr) * c.cfl / 2.0)
    work = estimate_cone_sim(c.n, c.t_end, c.dt_out, speed, sim.dr, c.cfl, c.order)
    check_work(work, "t", max_work)
    return max(work / (c.n * 4 * c.order + CONE_STEP_COST), 1.0)


def run_sim(args: argparse.Namespace) -> int:
    Q = _flux(args)
    m = _material(args)
    cfg = ConeSimConfig(
        Q=Q,
        t_end=args.t,
        n=args.n,
        material=m,
        r0=args.r0 * 1e-3,
        V=args.V * 1e-6,
        order=args.order,
        dt_out=min(args.dt_out, args.t),
        metric=args.metric,
    )
    sim = ConeSimulation(cfg)
    steps = check_sim_budget(sim, args.max_work)

    def over_budget() -> bool:  # the estimate bounds the run: more steps are an error
        if sim.steps > 4 * steps:
            raise ValueError(
                f"t: the run needed more than {4 * steps:.0f} steps, four times the estimate; "
                "reduce --t or --n, or raise --max-work"
            )
        return False

    res = sim.run(cancel=over_budget)
    steady = SteadyCone(Q, m, args.metric)
    d = {
        "Q_cm3s": args.Q,
        "n": args.n,
        "t_s": res.t.tolist(),
        "front_r_mm": (res.r_front * 1e3).tolist(),
        "front_speed_mm_s": (res.front_speed * 1e3).tolist(),
        "r_thin_mm": None if res.r_thin is None else res.r_thin * 1e3,
        "r_crit_steady_mm": steady.r_crit() * 1e3,
        "mass_error": res.mass_error,
        "min_h_mm": res.min_h * 1e3,
        "steps": res.steps,
        "runtime_s": res.runtime_s,
    }
    rt = "not reached" if res.r_thin is None else f"{d['r_thin_mm']:.4g} mm"
    lines = [
        f"front at t = {res.t[-1]:.3g} s: {d['front_r_mm'][-1]:.4g} mm",
        f"layer first thinner than h_start at r = {rt} "
        f"(steady theory {d['r_crit_steady_mm']:.4g} mm)",
        f"relative mass error {res.mass_error:.2e}, {res.steps} steps, {res.runtime_s:.3g} s",
    ]
    emit(args, d, "\n".join(lines))
    return 0


# -- the open questions of part 5: bidisperse spreading (5.84)–(5.85), fingering onset -------
def _declared_options(p: argparse.ArgumentParser, problem: str) -> None:
    """One ``--name`` option per parameter declared in :mod:`segcore.params` for ``problem``."""
    from ..params import PROBLEMS

    for prm in PROBLEMS[problem].params:  # unset options take the declared defaults later
        add_param(p, prm, "--" + prm.name.replace("_", "-"), dest=prm.name, default=None)


def _declared_values(args: argparse.Namespace, problem: str) -> Any:
    """The validated :class:`~segcore.params.ParamSet` of the options given."""
    from ..params import PROBLEMS

    prob = PROBLEMS[problem]
    given = {n: prob[n].parse(getattr(args, n)) for n in prob.names if getattr(args, n) is not None}
    return prob.values(**given)


def register_open(sub: argparse._SubParsersAction) -> None:
    """``cone-bidisperse`` and ``cone-fingering``."""
    p = sub.add_parser("cone-bidisperse", help="bidisperse spreading on a cone, (5.84)–(5.85)")
    _declared_options(p, "cone-bidisperse")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run_bidisperse)
    p = sub.add_parser("cone-fingering", help="growth of seeded azimuthal modes (§5.3.3)")
    _declared_options(p, "cone-fingering")
    add_param(
        p,
        FINGERING_T_SEED,
        "--t-seed",
        dest="t_seed",
        nargs="+",
        default=[0.5, 1.0, 2.0, 4.0],
        help=f"seeding times, 1 to 12 of them, each {FINGERING_T_SEED.range_text()} s",
    )
    add_param(p, FINGERING_WINDOW, "--window")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run_fingering)


def _dry_as_none(values: np.ndarray) -> list[float | None]:
    """φ̄ per snapshot, ``None`` where the cell is dry (φ̄ undefined, not an error)."""
    return [None if np.isnan(v) else float(v) for v in values]


def _fmt(v: float | None) -> str:
    return "  dry" if v is None else f"{v:.3f}"


def run_bidisperse(args: argparse.Namespace) -> int:
    from ..cone.bidisperse import BidisperseConfig, BidisperseSimulation, steady_concentration

    v = _declared_values(args, "cone-bidisperse")
    base = ConeSimConfig(Q=v["Q"] * 1e-6, t_end=v["t_end"], n=v["n"], dt_out=v["t_end"] / 8)
    cfg = BidisperseConfig(base, v["phi0"], v["alpha"], float(np.radians(v["dzeta"])))
    res = BidisperseSimulation(cfg).run_bidisperse()
    d = {
        **dict(v),
        "t_s": res.t.tolist(),
        "front_r_mm": (res.r_front * 1e3).tolist(),
        # null where no cell is wet yet (t = 0: nothing has passed the gate)
        "phi_front": _dry_as_none(res.phi_front),
        "phi_gate": _dry_as_none(res.phi_source),
        "phi_steady": steady_concentration(v["phi0"], v["alpha"]),
        "mass_error_small": res.mass_error_small,
        "mass_error_large": res.mass_error_large,
        "cells": res.work[0],
        "steps_estimated": res.work[1],
        "steps": res.steps,
    }
    lines = [
        f"t = {t:5.2f} s: front {r:6.1f} mm, φ̄ front {_fmt(a)}, φ̄ gate {_fmt(b)}"
        for t, r, a, b in zip(d["t_s"], d["front_r_mm"], d["phi_front"], d["phi_gate"],
                              strict=True)
    ]  # fmt: skip
    lines.append(
        f"steady w(φ̄) = φ₀: φ̄ = {d['phi_steady']:.4f}; phase mass errors "
        f"{res.mass_error_small:.1e}, {res.mass_error_large:.1e}; {res.steps} steps"
    )
    emit(args, d, "\n".join(lines))
    return 0


def run_fingering(args: argparse.Namespace) -> int:
    from ..cone.fingering import FingeringJob, fingers_fit

    v = _declared_values(args, "cone-fingering")
    base = ConeSimConfig(Q=v["Q"] * 1e-6, t_end=1.0, n=v["n"], R=0.45)
    job = FingeringJob(base, tuple(args.t_seed), v["mode"], v["amp"], v["n_theta"], args.window)
    scan = job.run_job()
    d = {
        **dict(v),
        "seeds": [
            {"t_seed_s": r.t_seed, "r_front_mm": r.r_front * 1e3, "h_front_mm": r.h_front * 1e3,
             "thin": r.thin, "growth_volume_per_s": r.growth_volume,
             "growth_front_per_s": r.growth_front, "mass_error": r.mass_error}
            for r in scan.runs
        ],
        "onset_mm": None if scan.onset is None else scan.onset * 1e3,
        "r_thin_mm": None if scan.r_thin is None else scan.r_thin * 1e3,
        "fingers_fig_5_11": float(fingers_fit(v["Q"])),
        "work_cell_steps": scan.work,
    }  # fmt: skip
    lines = [
        f"seed at {s['t_seed_s']:.2f} s: front {s['r_front_mm']:.1f} mm, h_f "
        f"{s['h_front_mm']:.3f} mm ({'< h_start' if s['thin'] else '≥ h_start'}): "
        f"σ = {s['growth_volume_per_s']:.3g} /s"
        for s in d["seeds"]
    ]
    onset = "none (no seeded mode grew)" if scan.onset is None else f"{d['onset_mm']:.1f} mm"
    lines.append(f"onset radius of mode {v['mode']}: {onset}; fig. 5.11: "
                 f"{d['fingers_fig_5_11']:.1f} fingers at Q = {v['Q']:g} cm³/s")  # fmt: skip
    emit(args, d, "\n".join(lines))
    return 0
