"""``segcore flux``: the derived quantities of a flux function (part 2 §3)."""

from __future__ import annotations

import argparse

from . import add_flux_options, add_param, emit, flux_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("flux", help="special points of a flux function")
    add_param(p, "gamma", default=None)
    add_flux_options(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    flux = flux_from_args(args, args.gamma)
    s = flux.summary()
    data = {"gamma": args.gamma, **s}
    lines = [f"{k:>8}: {v}" for k, v in data.items()]
    emit(args, data, "\n".join(lines))
    return 0
