"""``segcore graded``: the exact normally graded inflow solution (part 2 §6).

Prints the structure of fig. 11, ξ_B (6.3), ξ_C (6.4)/(6.13), ξ_F, φ_F and the named points;
with ``--at-xi`` also φ(ψ) at that ξ on N points spread evenly in ψ over [0, 1] with the
heights z(ψ) of the chosen velocity profile (4.2).  ``--ratio R`` estimates γ from a measured
ξ_C/ξ_B at ψ_A by inverting (6.28)–(6.29) (§6.3), then reports the solution for that γ.
"""

from __future__ import annotations

import argparse

from ..budget import check_work, estimate_points
from ..inflow.graded import gamma_from_ratio, graded, ratio_xiC_xiB
from ..profiles import parse_profile
from . import (
    add_flux_options,
    add_max_work,
    add_param,
    add_profile_option,
    add_profile_output,
    emit,
    flux_from_args,
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("graded", help="exact solution for a normally graded inflow (part 2 §6)")
    add_param(p, "gamma", default=None)
    add_param(p, "psiA", required=True)
    add_param(p, "Sr", default=1.0)
    add_flux_options(p)
    add_profile_option(p)
    add_param(p, "xi", "--at-xi", dest="at_xi", default=None, help="also φ(ψ) at this ξ >= 0")
    add_param(p, "n", help="number of ψ points of the --at-xi profile (>= 2)")
    add_param(
        p,
        "ratio",
        help="measured xi_C/xi_B: estimate gamma (cubic) from it and psiA (6.28)-(6.29)",
    )
    p.add_argument(
        "--normalised",
        action="store_true",
        help="--ratio is (xi_C/xi_B)/((1-psiA)/psiA), as in (6.31)",
    )
    add_max_work(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    psiA = args.psiA
    if args.at_xi is not None:
        check_work(estimate_points(args.n), "n", args.max_work)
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
    flux = flux_from_args(args, gamma)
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
