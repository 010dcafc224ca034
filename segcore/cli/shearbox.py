"""``segcore shearbox``: segregation time and steady profile of the shear box (part 3 §3.2).

t̂_s(Φ) from (3.7)–(3.10) and the (6.24) branch; with ``--Dr`` also the steady
segregation–remixing profile (3.12) with ∫φ dẑ = Φ (3.16)–(3.18) on N heights.
"""

from __future__ import annotations

import argparse
import math

from ..budget import check_work, estimate_points
from ..shearbox import Phi_c, segregation_time, steady_profile
from . import add_common_tail, add_flux_options, add_param, emit, flux_from_args, fmt_value


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "shearbox",
        help="shear-box segregation time and steady profile (part 3)",
        epilog="JSON: t_s is null when segregation never completes; t_s_infinite is then true "
        "(null values elsewhere mean 'undefined').",
    )
    add_param(p, "kappa", default=None)
    add_param(p, "Phi", required=True)
    add_param(p, "Sr", default=1.0)
    add_param(p, "Dr", default=None, help="diffusive remixing number D_r > 0: also the steady "
              "profile (3.12)")  # fmt: skip
    add_param(p, "n", help="number of heights of the steady profile (>= 2)")
    add_flux_options(p)
    add_common_tail(p, run)


def run(args: argparse.Namespace) -> int:
    Phi = args.Phi
    if args.Dr is not None:
        if args.Dr == 0:
            raise ValueError("--Dr must be > 0 for the steady profile (3.12), got 0")
        check_work(estimate_points(args.n), "n", args.max_work)
    flux = flux_from_args(args, args.kappa, "kappa")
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
        C = prof.C if math.isfinite(prof.C) else None  # Φ = 0 or 1: uniform, no constant
        data["steady"] = {"z": z, "phi": phi, "C": C}
        lines.append(f"  steady profile, Dr = {args.Dr:g} (C = {fmt_value(C)}):")
        lines += [f"    z = {a:.6f}  phi = {b:.6f}" for a, b in zip(z, phi, strict=True)]
    emit(args, data, "\n".join(lines))
    return 0
