"""``segcore solve``: a finite-volume solve of one named problem, with its error and cost.

Problems: ``homogeneous`` and ``graded`` inflow (the ξ-march of part 2, (4.3)), the
``shearbox`` (part 3, (3.2)–(3.3)) and the ``breaking-wave`` formation (part 4, (1.1)).
The JSON output has ``runtime_s``, ``steps``, ``l1_error`` (``null`` without an exact solution),
``mass_drift``, ``min_phi``, ``max_phi`` and the final ``profile`` (1D) or ``field`` (2D).
"""

from __future__ import annotations

import argparse
from typing import Any

from ..budget import check_work, estimate_fv
from ..numerics.problems import PROBLEMS, run_problem
from ..numerics.schemes import DEFAULT_SCHEME, SCHEME_NAMES, parse_scheme
from ..params import PARAMETERS
from . import add_flux_options, add_max_work, add_param, emit


def scheme_type(text: str) -> str:
    """argparse ``type`` of ``--scheme``: a name :func:`parse_scheme` knows (exit 2 otherwise)."""
    try:
        return parse_scheme(text).name
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_problem_options(p: argparse.ArgumentParser) -> None:
    """The problem parameters shared by ``solve`` and ``sweep``, typed from the declarations."""
    add_param(p, "gamma", "--gamma", "--kappa", default=None, dest="gamma",
              help="cubic asymmetry γ (κ in part 3) in [0, 1]")  # fmt: skip
    add_flux_options(p)
    add_param(p, "Sr", default=1.0)
    add_param(p, "phi0", default=None)
    add_param(p, "psiA", default=None)
    add_param(p, "Phi", default=None)
    add_param(p, "Dr", default=0.0)
    add_param(p, "theta_max", "--theta-max", dest="theta_max")
    add_param(p, "alpha", default=None)
    p.add_argument("--profile", default=None, help="bagnold | linear:ALPHA | exponential:BETA")
    add_param(p, "Hup")
    add_param(p, "Hdown")
    add_param(p, "nx", default=None, help="x cells (breaking wave; default 2n), >= 4")
    add_param(p, "cfl", default=None, help="CFL number in (0, 1] (<= 1/2 for MUSCL)")
    add_max_work(p)


def problem_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    keys = ["gamma", "family", "r", "Sr", "phi0", "psiA", "Phi", "Dr", "theta_max", "alpha",
            "profile", "Hup", "Hdown", "nx", "cfl"]  # fmt: skip
    return {k: getattr(args, k) for k in keys}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("solve", help="finite-volume solve with error, cost and conservation")
    p.add_argument("problem", choices=PROBLEMS)
    add_problem_options(p)
    add_param(p, PARAMETERS["n"].replace(default=200), help="cells across the depth (>= 2)")
    p.add_argument("--scheme", default=DEFAULT_SCHEME, type=scheme_type,
                   help=f"one of {', '.join(SCHEME_NAMES)}")  # fmt: skip
    g = p.add_mutually_exclusive_group()
    add_param(g, "xi", help="downstream distance ξ (inflow), in [0, 1e6]")
    add_param(g, "t", help="final time (shearbox, breaking-wave), in [0, 1e6]")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    inflow = args.problem in ("homogeneous", "graded")
    if inflow and args.xi is None:
        raise ValueError(f"--xi is required for {args.problem} (a number >= 0)")
    if not inflow and args.t is None:
        raise ValueError(f"--t is required for {args.problem} (a number >= 0)")
    kw = dict(n=args.n, scheme=args.scheme, xi=args.xi, t=args.t, **problem_kwargs(args))
    costly = f"n, {'xi' if inflow else 't'}" + (", cfl" if args.cfl is not None else "")
    check_work(estimate_fv(args.problem, **kw), costly, args.max_work)
    out = run_problem(args.problem, **kw)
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
