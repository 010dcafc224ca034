"""``segcore homogeneous``: the exact homogeneous-inflow solution (part 2 §5).

Prints the structure of fig. 8, ξ_F (5.14), ξ_E (5.8) and the named points; with ``--at-xi``
also the concentration profile φ(ψ) at that ξ on N points spread evenly in ψ over [0, 1],
with the heights z(ψ) of the chosen velocity profile (4.2).
"""

from __future__ import annotations

import argparse
import math

from ..flux import check_unit, make_flux
from ..inflow.homogeneous import homogeneous
from ..profiles import parse_profile
from . import add_flux_options, add_profile_option, add_profile_output, emit


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("homogeneous", help="exact solution for a homogeneous inflow (part 2 §5)")
    p.add_argument("--gamma", type=float, default=None, help="asymmetry parameter in [0, 1]")
    p.add_argument("--phi0", type=float, required=True, help="inflow concentration in [0, 1]")
    p.add_argument("--Sr", type=float, default=1.0, help="segregation number > 0")
    add_flux_options(p)
    add_profile_option(p)
    p.add_argument("--at-xi", type=float, default=None, help="downstream position ξ >= 0")
    p.add_argument("--n", type=int, default=101, help="number of ψ points (>= 2)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.gamma is not None:
        check_unit("gamma", args.gamma)
    phi0 = check_unit("phi0", args.phi0)
    if not (math.isfinite(args.Sr) and args.Sr > 0):
        raise ValueError(f"--Sr must be a finite number > 0, got {args.Sr!r}")
    if args.n < 2:
        raise ValueError(f"--n must be an integer >= 2, got {args.n}")
    if args.at_xi is not None and not (math.isfinite(args.at_xi) and args.at_xi >= 0):
        raise ValueError(f"--at-xi must be a finite number >= 0, got {args.at_xi!r}")
    prof = parse_profile(args.profile)
    if args.family in ("cubic", "quartic") and args.gamma is None:
        raise ValueError("--gamma is required for this family (a number in [0, 1])")
    flux = make_flux(args.family, gamma=args.gamma, r=args.r)
    sol = homogeneous(phi0, args.Sr, flux=flux)
    data = sol.to_dict(prof)
    data["gamma"] = args.gamma
    data["family"] = args.family
    data["profile_spec"] = prof.spec()
    lines = [
        f"homogeneous inflow, {flux!r}, phi0 = {phi0:g}, Sr = {args.Sr:g}",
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
