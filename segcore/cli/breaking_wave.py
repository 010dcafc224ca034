"""``segcore breaking-wave``: the steady breaking size-segregation wave (part 4, §2).

Gajjar et al. (2016), J. Fluid Mech. 794: structure (convex lens, non-convex lens or lens-tail),
u_wave (1.13), ψ_R and z_R (2.4), lens and total wave length, the named points A–G in (ξ, ψ)
and in physical (x, z), and optionally φ(z) on a vertical section x = X.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ..budget import check_work, estimate_points
from ..waves.breaking import BreakingWaveSolution, breaking_wave
from . import add_flux_options, add_max_work, add_param, emit, flux_from_args


def add_wave_arguments(p: argparse.ArgumentParser) -> None:
    """The options that define a wave (shared with ``segcore paths``)."""
    add_param(p, "gamma", default=None)
    add_flux_options(p)
    add_param(p, "alpha", default=None, help="linear profile (2.40), 0 <= alpha < 1")
    p.add_argument(
        "--profile",
        default=None,
        help="velocity profile: linear:ALPHA, bagnold or exponential:BETA (not with --alpha)",
    )
    add_param(p, "Hup", help="top of the wave, in [0, 1] (default 0.9)")
    add_param(p, "Hdown", help="bottom of the wave, in [0, 1] (default 0.1)")
    add_param(p, "Sr", default=1.0, help="segregation number S_r in [1e-6, 1e6] (default 1)")
    add_max_work(p)
    p.add_argument("--json", action="store_true", help="print JSON")


def wave_from_args(args: argparse.Namespace) -> BreakingWaveSolution:
    """Build the wave from parsed options (ValueError on bad input)."""
    if args.profile is None and args.alpha is None:
        raise ValueError("--alpha (a number in [0, 1)) or --profile is required")
    if args.profile is not None and args.alpha is not None:
        raise ValueError(
            f"--alpha applies only to the linear profile (2.40) and cannot be combined with "
            f"--profile {args.profile} (give --profile linear:ALPHA or --alpha alone)"
        )
    flux = flux_from_args(args, args.gamma)
    return breaking_wave(
        flux=flux,
        alpha=args.alpha,
        profile=args.profile,
        Hup=args.Hup,
        Hdown=args.Hdown,
        Sr=args.Sr,
    )


def wave_summary(sol: BreakingWaveSolution) -> dict[str, Any]:
    """The JSON keys shared by the wave commands."""
    d = sol.to_dict()
    keys = ("u_wave", "psi_R", "z_R", "lens_length", "lens_length_nominal", "wave_length")
    wl = sol.values.get("wave_length")
    return {
        "structure": sol.structure,
        **{k: sol.values.get(k) for k in keys},
        # γ = 1 (F′(1) = 0): ξ_F = −∞, the tail is unbounded; wave_length and x_F are null
        "wave_length_infinite": wl is not None and not np.isfinite(wl),
        "points": d["points"],
        "points_xz": d["points_xz"],
        "params": d["params"],
        "values": {
            k: v
            for k, v in d.items()
            if k not in ("points", "points_xz", "params", "problem", "structure")
        },
    }


def _g(v: float | None) -> str:
    return "-inf" if v is None else f"{v:.6g}"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "breaking-wave",
        help="steady breaking size-segregation wave (part 4)",
        description=(
            "Steady breaking size-segregation wave (part 4, section 2). At gamma = 1 (F'(1) = 0) "
            "the tail is unbounded (xi_F = -inf): wave_length and the x of point F are null "
            "in the JSON and wave_length_infinite is true."
        ),
    )
    add_wave_arguments(p)
    add_param(p, "x", "--at-x", default=None, dest="at_x",
              help="also give phi(z) on the section x = X, |X| <= 1e6")  # fmt: skip
    add_param(p, "n", help="points of the --at-x profile (>= 2)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.at_x is not None:
        check_work(estimate_points(args.n), "n", args.max_work)
    sol = wave_from_args(args)
    data = wave_summary(sol)
    lines = [f"structure: {sol.structure}"]
    for k in ("u_wave", "psi_R", "z_R", "lens_length", "wave_length"):
        lines.append(f"{k:>12}: {data[k]}")
    if data["wave_length_infinite"]:
        lines.append("  (gamma = 1: unbounded tail, xi_F = -inf, infinite wave length)")
    for k, (x, z) in data["points_xz"].items():
        xi, psi = data["points"][k]
        lines.append(f"  {k}: (xi, psi) = ({_g(xi)}, {_g(psi)})   (x, z) = ({_g(x)}, {_g(z)})")
    if args.at_x is not None:
        prof = sol.profile_at_x(args.at_x, args.n)
        data["profile"] = {"x": prof["x"], "z": prof["z"], "phi": prof["phi"]}
        lines.append(f"profile at x = {args.at_x:g}: " + " ".join(f"{v:.4f}" for v in prof["phi"]))
    emit(args, data, "\n".join(lines))
    return 0
