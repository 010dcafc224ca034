"""``segcore flux``: the derived quantities of a flux function (part 2 §3)."""

from __future__ import annotations

import argparse

from ..flux import FLUXES, make_flux
from . import emit


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("flux", help="special points of a flux function")
    p.add_argument("--gamma", type=float, default=None, help="asymmetry parameter in [0, 1]")
    p.add_argument("--r", type=float, default=None, help="Tunuguntla ratio r in [1, 100]")
    p.add_argument("--family", default="cubic", help=f"one of {', '.join(sorted(FLUXES))}")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.family in ("cubic", "quartic") and args.gamma is None:
        raise ValueError("--gamma is required for this family (a number in [0, 1])")
    flux = make_flux(args.family, gamma=args.gamma, r=args.r)
    s = flux.summary()
    data = {"gamma": args.gamma, **s}
    lines = [f"{k:>8}: {v}" for k, v in data.items()]
    emit(args, data, "\n".join(lines))
    return 0
