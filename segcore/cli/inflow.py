"""Shared pieces of the exact inflow subcommands ``homogeneous`` and ``graded`` (part 2 §5, §6).

Gajjar & Gray (2014), J. Fluid Mech. 757: the options of both inflows, the φ(ψ) profile at
``--at-xi`` with the heights z(ψ) of the velocity profile (4.2), and the common JSON payload.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..budget import check_work, estimate_points
from ..profiles import VelocityProfile, parse_profile
from . import add_flux_options, add_param, add_profile_option, add_profile_output, emit

__all__ = ["add_inflow_options", "inflow_profile", "inflow_data", "finish_inflow"]


def add_inflow_options(p: argparse.ArgumentParser, inlet: str) -> None:
    """The options of the exact inflow subcommands (part 2 §5, §6).

    ``--gamma``, the inflow parameter ``inlet`` (``phi0`` or ``psiA``, required), ``--Sr``,
    the flux options, ``--profile`` (4.2), ``--at-xi`` and ``--n`` of the φ(ψ) profile.
    """
    add_param(p, "gamma", default=None)
    add_param(p, inlet, required=True)
    add_param(p, "Sr", default=1.0)
    add_flux_options(p)
    add_profile_option(p)
    add_param(p, "xi", "--at-xi", dest="at_xi", default=None, help="also φ(ψ) at this ξ >= 0")
    add_param(p, "n", help="number of ψ points of the --at-xi profile (>= 2)")


def inflow_profile(args: argparse.Namespace) -> VelocityProfile:
    """The velocity profile of ``--profile``; the work of ``--at-xi`` is checked first."""
    if args.at_xi is not None:
        check_work(estimate_points(args.n), "n", args.max_work)
    return parse_profile(args.profile)


def inflow_data(
    args: argparse.Namespace, sol: Any, prof: VelocityProfile, gamma: float | None
) -> dict[str, Any]:
    """The JSON payload of an inflow solution: its fields, γ, the family and the profile."""
    data = sol.to_dict(prof)
    data["gamma"] = gamma
    data["family"] = args.family
    data["profile_spec"] = prof.spec()
    return data


def finish_inflow(
    args: argparse.Namespace,
    sol: Any,
    prof: VelocityProfile,
    data: dict[str, Any],
    lines: list[str],
) -> int:
    """Add the ``--at-xi`` profile when asked, print the result; the exit code 0."""
    if args.at_xi is not None:
        add_profile_output(sol, args.at_xi, args.n, prof, data, lines)
    emit(args, data, "\n".join(lines))
    return 0
