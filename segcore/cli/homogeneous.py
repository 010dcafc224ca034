"""``segcore homogeneous``: the exact homogeneous-inflow solution (part 2 §5).

Prints the structure of fig. 8, ξ_F (5.14), ξ_E (5.8) and the named points; with ``--at-xi``
also the concentration profile φ(ψ) at that ξ on N points spread evenly in ψ over [0, 1],
with the heights z(ψ) of the chosen velocity profile (4.2).
"""

from __future__ import annotations

import argparse

from ..budget import check_work, estimate_points
from ..inflow.homogeneous import homogeneous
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
    p = sub.add_parser("homogeneous", help="exact solution for a homogeneous inflow (part 2 §5)")
    add_param(p, "gamma", default=None)
    add_param(p, "phi0", required=True)
    add_param(p, "Sr", default=1.0)
    add_flux_options(p)
    add_profile_option(p)
    add_param(p, "xi", "--at-xi", dest="at_xi", default=None, help="also φ(ψ) at this ξ >= 0")
    add_param(p, "n", help="number of ψ points of the --at-xi profile (>= 2)")
    add_max_work(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    prof = parse_profile(args.profile)
    if args.at_xi is not None:
        check_work(estimate_points(args.n), "n", args.max_work)
    flux = flux_from_args(args, args.gamma)
    sol = homogeneous(args.phi0, args.Sr, flux=flux)
    data = sol.to_dict(prof)
    data["gamma"] = args.gamma
    data["family"] = args.family
    data["profile_spec"] = prof.spec()
    lines = [
        f"homogeneous inflow, {flux!r}, phi0 = {args.phi0:g}, Sr = {args.Sr:g}",
        f"  structure: {sol.structure}",
        f"  xi_F = {_fmt(sol.values['xi_F'])}   xi_E = {_fmt(sol.values['xi_E'])}",
        "  points (xi, psi): "
        + ", ".join(f"{k} = ({v[0]:.6g}, {v[1]:.6g})" for k, v in sol.points.items()),
    ]
    if args.at_xi is not None:
        add_profile_output(sol, args.at_xi, args.n, prof, data, lines)
    emit(args, data, "\n".join(lines))
    return 0


def _fmt(v: float | None) -> str:
    return "undefined" if v is None else f"{v:.10g}"
