"""``segcore map``: the velocity-integrated coordinate ψ(z) of (4.2), part 2, and its inverse."""

from __future__ import annotations

import argparse

import numpy as np

from ..profiles import parse_profile
from . import emit


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("map", help="map heights z to psi (4.2) or back, for a velocity profile")
    p.add_argument(
        "--profile", default="plug", help="plug | bagnold | linear:ALPHA | exponential:BETA"
    )
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--z", type=float, nargs="+", help="heights in [0, 1]")
    g.add_argument("--psi", type=float, nargs="+", help="psi values in [0, 1]")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def _check(name: str, values: list[float]) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)) or np.any(arr < 0) or np.any(arr > 1):
        raise ValueError(f"--{name} values must lie in [0, 1], got {values}")
    return arr


def run(args: argparse.Namespace) -> int:
    prof = parse_profile(args.profile)
    if args.z is not None:
        z = _check("z", args.z)
        psi = prof.psi(z)
    else:
        psi = _check("psi", args.psi)
        z = prof.z_of_psi(psi)
    data = {"profile": prof.spec(), "z": z, "psi": psi}
    rows = "\n".join(f"  z = {a:.10f}   psi = {b:.10f}" for a, b in zip(z, psi, strict=True))
    emit(args, data, f"profile {prof.spec()}\n{rows}")
    return 0
