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


#: valid range of each flux parameter, for the error messages
PARAM_RANGES = {"gamma": "[0, 1]", "r": "[1, 100]"}


def check_family_params(family: str, **given: float | None) -> None:
    """``ValueError`` naming the parameters (and ranges) of ``family`` if others were given."""
    if family not in FLUXES:
        return  # make_flux names the valid families
    takes = sorted(FLUXES[family][1])
    extra = sorted(k for k, v in given.items() if v is not None and k not in takes)
    if extra and takes:
        need = ", ".join(f"--{k} in {PARAM_RANGES.get(k, '?')}" for k in takes)
        got = ", ".join(f"--{k}" for k in extra)
        raise ValueError(f"flux family {family!r} takes {need}; got {got}")


def run(args: argparse.Namespace) -> int:
    if args.family in ("cubic", "quartic") and args.gamma is None:
        raise ValueError("--gamma is required for this family (a number in [0, 1])")
    check_family_params(args.family, gamma=args.gamma, r=args.r)
    flux = make_flux(args.family, gamma=args.gamma, r=args.r)
    s = flux.summary()
    data = {"gamma": args.gamma, **s}
    lines = [f"{k:>8}: {v}" for k, v in data.items()]
    emit(args, data, "\n".join(lines))
    return 0
