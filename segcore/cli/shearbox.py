"""``segcore shearbox``: segregation time and steady profile of the shear box (part 3 §3.2).

t̂_s(Φ) from (3.7)–(3.10) and the (6.24) branch; with ``--Dr`` also the steady
segregation–remixing profile (3.12) with ∫φ dẑ = Φ (3.16)–(3.18) on N heights.
"""

from __future__ import annotations

import argparse
import math

from ..flux import check_unit, make_flux
from ..shearbox import Phi_c, segregation_time, steady_profile
from . import add_flux_options, emit


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "shearbox",
        help="shear-box segregation time and steady profile (part 3)",
        epilog="JSON: t_s is null when segregation never completes; t_s_infinite is then true "
        "(null values elsewhere mean 'undefined').",
    )
    p.add_argument("--kappa", type=float, default=None, help="asymmetry parameter in [0, 1]")
    p.add_argument("--Phi", type=float, required=True, help="small-particle fraction in [0, 1]")
    p.add_argument("--Sr", type=float, default=1.0, help="segregation number > 0")
    p.add_argument("--Dr", type=float, default=None, help="diffusive remixing number > 0")
    p.add_argument("--n", type=int, default=101, help="number of heights (>= 2)")
    add_flux_options(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    Phi = check_unit("Phi", args.Phi)
    if args.kappa is not None:
        check_unit("kappa", args.kappa)
    if not (math.isfinite(args.Sr) and args.Sr > 0):
        raise ValueError(f"--Sr must be a finite number > 0, got {args.Sr!r}")
    if args.Dr is not None and not (math.isfinite(args.Dr) and args.Dr > 0):
        raise ValueError(f"--Dr must be a finite number > 0, got {args.Dr!r}")
    if args.n < 2:
        raise ValueError(f"--n must be an integer >= 2, got {args.n}")
    if args.family in ("cubic", "quartic") and args.kappa is None:
        raise ValueError("--kappa is required for this family (a number in [0, 1])")
    flux = make_flux(args.family, gamma=args.kappa, r=args.r)
    ts = float(segregation_time(Phi, args.Sr, flux=flux))
    pc = Phi_c(flux=flux)
    data: dict = {
        "kappa": args.kappa,
        "family": args.family,
        "Phi": Phi,
        "Sr": args.Sr,
        "t_s": ts,  # JSON null when infinite: see t_s_infinite
        "t_s_infinite": math.isinf(ts),
        "Phi_c": pc,
    }
    lines = [
        f"shear box, {flux!r}, Phi = {Phi:g}, Sr = {args.Sr:g}",
        f"  t_s = {ts:.10g}" + ("" if pc is None else f"   Phi_c = {pc:.10g}"),
    ]
    if args.Dr is not None:
        z, phi, prof = steady_profile(Phi, args.Sr, args.Dr, flux=flux, n=args.n)
        data["Dr"] = args.Dr
        data["steady"] = {"z": z, "phi": phi, "C": prof.C}
        lines.append(f"  steady profile, Dr = {args.Dr:g} (C = {prof.C:.10g}):")
        lines += [f"    z = {a:.6f}  phi = {b:.6f}" for a, b in zip(z, phi, strict=True)]
    emit(args, data, "\n".join(lines))
    return 0
