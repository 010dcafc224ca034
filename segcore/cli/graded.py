"""``segcore graded``: the exact normally graded inflow solution (part 2 §6).

Prints the structure of fig. 11, ξ_B (6.3), ξ_C (6.4)/(6.13), ξ_F, φ_F and the named points;
with ``--at-xi`` also φ(ψ) at that ξ on N points spread evenly in ψ over [0, 1] with the
heights z(ψ) of the chosen velocity profile (4.2).  ``--ratio R`` estimates γ from a measured
ξ_C/ξ_B at ψ_A by inverting (6.28)–(6.29) (§6.3), then reports the solution for that γ.
"""

from __future__ import annotations

import argparse

from ..inflow.graded import gamma_from_ratio, graded, ratio_xiC_xiB
from . import add_common_tail, add_param, flux_from_args, fmt_value
from .inflow import add_inflow_options, finish_inflow, inflow_data, inflow_profile


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("graded", help="exact solution for a normally graded inflow (part 2 §6)")
    add_inflow_options(p, "psiA")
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
    add_common_tail(p, run)


def run(args: argparse.Namespace) -> int:
    psiA = args.psiA
    prof = inflow_profile(args)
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
    data.update(inflow_data(args, sol, prof, gamma))
    data["ratio_xiC_xiB"] = ratio_xiC_xiB(psiA, flux=flux) if 0 < psiA < 1 else None
    v = sol.values
    lines += [
        f"normally graded inflow, {flux!r}, psiA = {psiA:g}, Sr = {args.Sr:g}",
        f"  structure: {sol.structure}"
        + (f" ({sol.params['variant']})" if sol.params.get("variant") else ""),
        f"  xi_B = {fmt_value(v['xi_B'])}   xi_C = {fmt_value(v['xi_C'])}"
        f"   xi_F = {fmt_value(v['xi_F'])}   phi_F = {fmt_value(v['phi_F'])}",
        "  points (xi, psi): "
        + ", ".join(f"{k} = ({p[0]:.6g}, {p[1]:.6g})" for k, p in sol.points.items()),
    ]
    return finish_inflow(args, sol, prof, data, lines)
