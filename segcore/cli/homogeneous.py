"""``segcore homogeneous``: the exact homogeneous-inflow solution (part 2 §5).

Prints the structure of fig. 8, ξ_F (5.14), ξ_E (5.8) and the named points; with ``--at-xi``
also the concentration profile φ(ψ) at that ξ on N points spread evenly in ψ over [0, 1],
with the heights z(ψ) of the chosen velocity profile (4.2).
"""

from __future__ import annotations

import argparse

from ..inflow.homogeneous import homogeneous
from . import add_common_tail, flux_from_args, fmt_value
from .inflow import add_inflow_options, finish_inflow, inflow_data, inflow_profile


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("homogeneous", help="exact solution for a homogeneous inflow (part 2 §5)")
    add_inflow_options(p, "phi0")
    add_common_tail(p, run)


def run(args: argparse.Namespace) -> int:
    prof = inflow_profile(args)
    flux = flux_from_args(args, args.gamma)
    sol = homogeneous(args.phi0, args.Sr, flux=flux)
    data = inflow_data(args, sol, prof, args.gamma)
    lines = [
        f"homogeneous inflow, {flux!r}, phi0 = {args.phi0:g}, Sr = {args.Sr:g}",
        f"  structure: {sol.structure}",
        f"  xi_F = {fmt_value(sol.values['xi_F'])}   xi_E = {fmt_value(sol.values['xi_E'])}",
        "  points (xi, psi): "
        + ", ".join(f"{k} = ({v[0]:.6g}, {v[1]:.6g})" for k, v in sol.points.items()),
    ]
    return finish_inflow(args, sol, prof, data, lines)
