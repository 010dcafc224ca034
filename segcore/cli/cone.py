"""``segcore cone-fit``, ``segcore cone`` and ``segcore cone-sim``: spreading on a cone (part 5).

* ``cone-fit`` — least-squares fits of Tables B and C, h_crit (erratum 1), h_stop, h_start;
* ``cone`` — the steady axisymmetric theory (5.59)–(5.63) at given radii;
* ``cone-sim`` — the time-dependent axisymmetric depth-averaged model of §5.4.

Units on the command line: flux in cm³/s, lengths in mm, angles in degrees, time in s.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from ..budget import CONE_STEP_COST, check_work, estimate_cone_sim, estimate_points
from ..cone.fits import cone_fit
from ..cone.material import Material, table_a_material
from ..cone.simulation import GATE_RADIUS, ConeSimConfig, ConeSimulation
from ..cone.steady import METRICS, SteadyCone, check_flux
from ..params import PARAMETERS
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
