"""``segcore solve``: a finite-volume solve of one named problem, with its error and cost.

Problems: ``homogeneous`` and ``graded`` inflow (the ξ-march of part 2, (4.3)), the
``shearbox`` (part 3, (3.2)–(3.3)) and the ``breaking-wave`` formation (part 4, (1.1)).
The JSON output has ``runtime_s``, ``steps``, ``l1_error`` (``null`` without an exact solution),
``mass_drift``, ``min_phi``, ``max_phi`` and the final ``profile`` (1D) or ``field`` (2D).
"""

from __future__ import annotations

import argparse
from typing import Any

from ..numerics.problems import PROBLEMS, run_problem
from ..numerics.schemes import DEFAULT_SCHEME, SCHEME_NAMES
from . import add_flux_options, emit


def add_problem_options(p: argparse.ArgumentParser) -> None:
    """The problem parameters shared by ``solve`` and ``sweep``."""
    p.add_argument("--gamma", "--kappa", type=float, default=None, dest="gamma",
                   help="cubic asymmetry γ (κ in part 3) in [0, 1]")  # fmt: skip
    add_flux_options(p)
    p.add_argument("--Sr", type=float, default=1.0, help="segregation number > 0")
    p.add_argument("--phi0", type=float, default=None, help="homogeneous inflow φ₀ in [0, 1]")
    p.add_argument("--psiA", type=float, default=None, help="graded inflow interface ψ_A in [0, 1]")
    p.add_argument("--Phi", type=float, default=None, help="shear-box small fraction Φ in [0, 1]")
    p.add_argument("--Dr", type=float, default=0.0, help="diffusive remixing D_r >= 0")
    p.add_argument("--theta-max", type=float, default=30.0, dest="theta_max",
                   help="shear-box angle θ_max in (0, 90) degrees; height 1/tan θ_max")  # fmt: skip
    p.add_argument("--alpha", type=float, default=None, help="linear-profile slip α in [0, 1)")
    p.add_argument("--profile", default=None, help="bagnold | linear:ALPHA | exponential:BETA")
    p.add_argument("--Hup", type=float, default=0.9, help="upstream interface height in [0, 1]")
    p.add_argument("--Hdown", type=float, default=0.1, help="downstream height, < Hup")
    p.add_argument("--nx", type=int, default=None, help="x cells (breaking wave; default 2n)")
    p.add_argument("--cfl", type=float, default=None, help="CFL number (≤ 1/2 for MUSCL)")


def problem_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    keys = ["gamma", "family", "r", "Sr", "phi0", "psiA", "Phi", "Dr", "theta_max", "alpha",
            "profile", "Hup", "Hdown", "nx", "cfl"]  # fmt: skip
    return {k: getattr(args, k) for k in keys}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("solve", help="finite-volume solve with error, cost and conservation")
    p.add_argument("problem", choices=PROBLEMS)
    add_problem_options(p)
    p.add_argument("--n", type=int, default=200, help="cells across the depth (>= 2)")
    p.add_argument("--scheme", default=DEFAULT_SCHEME, help=f"one of {', '.join(SCHEME_NAMES)}")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--xi", type=float, default=None, help="downstream distance ξ (inflow)")
    g.add_argument("--t", type=float, default=None, help="final time (shearbox, breaking-wave)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.n < 2:
        raise ValueError(f"--n must be an integer >= 2, got {args.n}")
    inflow = args.problem in ("homogeneous", "graded")
    if inflow and args.xi is None:
        raise ValueError(f"--xi is required for {args.problem} (a number >= 0)")
    if not inflow and args.t is None:
        raise ValueError(f"--t is required for {args.problem} (a number >= 0)")
    out = run_problem(args.problem, n=args.n, scheme=args.scheme, xi=args.xi, t=args.t,
                      **problem_kwargs(args))  # fmt: skip
    l1 = out["l1_error"]
    lines = [
        f"{args.problem}: scheme {out['scheme']}, n = {args.n}",
        f"  runtime {out['runtime_s']:.4g} s, {out['steps']} steps",
        f"  L1 error {'n/a' if l1 is None else format(l1, '.4e')}, mass drift "
        f"{out['mass_drift']:.3e}, phi in [{out['min_phi']:.6g}, {out['max_phi']:.6g}]",
    ]
    if l1 is None and out.get("l1_exact_Dr0") is not None:  # inflow with D_r > 0
        lines.append(f"  L1 distance to the exact D_r = 0 solution: {out['l1_exact_Dr0']:.4e}")
    if out.get("l1_steady") is not None:
        lines.append(f"  L1 distance to the steady profile (3.14): {out['l1_steady']:.4e}")
    emit(args, out, "\n".join(lines))
    return 0
