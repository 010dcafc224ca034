"""``segcore graded``: the exact normally graded inflow solution (part 2 §6).

Prints the structure of fig. 11, ξ_B (6.3), ξ_C (6.4)/(6.13), ξ_F, φ_F and the named points;
with ``--at-xi`` also φ(ψ) at that ξ on N points spread evenly in ψ over [0, 1] with the
heights z(ψ) of the chosen velocity profile (4.2).  ``--ratio R`` estimates γ from a measured
ξ_C/ξ_B at ψ_A by inverting (6.28)–(6.29) (§6.3), then reports the solution for that γ.
"""

from __future__ import annotations

import argparse
import math

from ..flux import check_unit, make_flux
from ..inflow.graded import gamma_from_ratio, graded, ratio_xiC_xiB
from ..profiles import parse_profile
from . import add_flux_options, add_profile_option, add_profile_output, emit


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("graded", help="exact solution for a normally graded inflow (part 2 §6)")
    p.add_argument("--gamma", type=float, default=None, help="asymmetry parameter in [0, 1]")
    p.add_argument("--psiA", type=float, required=True, help="inflow interface height in [0, 1]")
    p.add_argument("--Sr", type=float, default=1.0, help="segregation number > 0")
    add_flux_options(p)
    add_profile_option(p)
    p.add_argument("--at-xi", type=float, default=None, help="downstream position ξ >= 0")
    p.add_argument("--n", type=int, default=101, help="number of ψ points (>= 2)")
    p.add_argument(
        "--ratio",
        type=float,
        default=None,
        help="measured xi_C/xi_B: estimate gamma (cubic) from it and psiA (6.28)-(6.29)",
    )
    p.add_argument(
        "--normalised",
        action="store_true",
        help="--ratio is (xi_C/xi_B)/((1-psiA)/psiA), as in (6.31)",
    )
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    psiA = check_unit("psiA", args.psiA)
    if args.gamma is not None:
        check_unit("gamma", args.gamma)
    if not (math.isfinite(args.Sr) and args.Sr > 0):
        raise ValueError(f"--Sr must be a finite number > 0, got {args.Sr!r}")
    if args.n < 2:
        raise ValueError(f"--n must be an integer >= 2, got {args.n}")
    if args.at_xi is not None and not (math.isfinite(args.at_xi) and args.at_xi >= 0):
        raise ValueError(f"--at-xi must be a finite number >= 0, got {args.at_xi!r}")
    prof = parse_profile(args.profile)
    gamma = args.gamma
    data: dict = {}
    lines: list[str] = []
    if args.ratio is not None:
        if args.family != "cubic":
            raise ValueError("--ratio estimates the cubic gamma: use --family cubic")
        gamma = gamma_from_ratio(args.ratio, psiA, normalised=args.normalised)
        data.update(ratio=args.ratio, normalised=args.normalised, gamma_estimate=gamma)
        lines.append(
            f"gamma estimated from xi_C/xi_B = {args.ratio:g} at psiA = {psiA:g}: {gamma:.6g}"
        )
    if args.family in ("cubic", "quartic") and gamma is None:
        raise ValueError("--gamma is required for this family (a number in [0, 1])")
    flux = make_flux(args.family, gamma=gamma, r=args.r)
    sol = graded(psiA, args.Sr, flux=flux)
    data.update(sol.to_dict(prof))
    data["gamma"] = gamma
    data["family"] = args.family
    data["profile_spec"] = prof.spec()
    data["ratio_xiC_xiB"] = ratio_xiC_xiB(psiA, flux=flux) if 0 < psiA < 1 else None
    v = sol.values
    lines += [
        f"normally graded inflow, {flux!r}, psiA = {psiA:g}, Sr = {args.Sr:g}",
        f"  structure: {sol.structure}"
        + (f" ({sol.params['variant']})" if sol.params.get("variant") else ""),
        f"  xi_B = {_fmt(v['xi_B'])}   xi_C = {_fmt(v['xi_C'])}   xi_F = {_fmt(v['xi_F'])}"
        f"   phi_F = {_fmt(v['phi_F'])}",
        "  points (xi, psi): "
        + ", ".join(f"{k} = ({p[0]:.6g}, {p[1]:.6g})" for k, p in sol.points.items()),
    ]
    if args.at_xi is not None:
        add_profile_output(sol, args.at_xi, args.n, prof, data, lines)
    emit(args, data, "\n".join(lines))
    return 0


def _fmt(v: float | None) -> str:
    return "undefined" if v is None else f"{v:.10g}"
