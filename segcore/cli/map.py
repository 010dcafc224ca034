"""``segcore map``: the velocity-integrated coordinate ψ(z) of (4.2), part 2, and its inverse."""

from __future__ import annotations

import argparse

import numpy as np

from ..budget import check_work, estimate_points
from ..profiles import parse_profile
from . import add_max_work, add_param, emit


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("map", help="map heights z to psi (4.2) or back, for a velocity profile")
    p.add_argument(
        "--profile", default="plug", help="plug | bagnold | linear:ALPHA | exponential:BETA"
    )
    g = p.add_mutually_exclusive_group(required=True)
    add_param(g, "z", nargs="+", help="heights in [0, 1]")
    add_param(g, "psi", nargs="+", help="psi values in [0, 1]")
    add_max_work(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def _check(name: str, values: list[float], max_work: float) -> np.ndarray:
    check_work(estimate_points(len(values)), name, max_work)
    return np.asarray(values, dtype=float)  # each value parsed by its declaration


def run(args: argparse.Namespace) -> int:
    prof = parse_profile(args.profile)
    if args.z is not None:
        z = _check("z", args.z, args.max_work)
        psi = prof.psi(z)
    else:
        psi = _check("psi", args.psi, args.max_work)
        z = prof.z_of_psi(psi)
    data = {"profile": prof.spec(), "z": z, "psi": psi}
    rows = "\n".join(f"  z = {a:.10f}   psi = {b:.10f}" for a, b in zip(z, psi, strict=True))
    emit(args, data, f"profile {prof.spec()}\n{rows}")
    return 0
