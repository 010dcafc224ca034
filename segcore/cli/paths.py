"""``segcore paths``: particle paths and recirculation times through a breaking wave.

Gajjar et al. (2016), J. Fluid Mech. 794, §3: for each entry height, the exit height, the
recirculation time between the start line and back, the regions visited (lens, tail) and
the path x[], z[] in the wave frame.
"""

from __future__ import annotations

import argparse

from ..budget import check_work, estimate_paths
from ..params import PARAMETERS
from ..waves.paths import critical_heights, particle_paths
from . import add_param, emit
from .breaking_wave import add_wave_arguments, wave_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("paths", help="particle paths and recirculation times (part 4 §3)")
    add_wave_arguments(p)
    p.add_argument("--species", required=True, choices=["large", "small"])
    add_param(
        p,
        "z",
        "--z-enter",
        nargs="+",
        required=True,
        dest="z_enter",
        help="entry heights (small: z_R < z < Hup; large: Hdown < z < z_R)",
    )
    add_param(
        p,
        "x",
        "--x-start",
        default=None,
        dest="x_start",
        help=(
            "start/finish line, a finite x (default: 10%% of the wave length outside it; small "
            "particles may also start inside the tail, any x < x_A; at gamma = 1 the tail is "
            "unbounded, xi_F = -inf, and the default for small particles is "
            "x_A - 2.3 (x_end - x_A), x_end the downstream end of the wave: -0.8334 for "
            "alpha = 0.5, Hup/Hdown = 0.9/0.1, Sr = 1)"
        ),
    )
    add_param(p, PARAMETERS["n"].replace(default=100, bounds=(4, 10**7)),
              help="samples per path piece (>= 4)")  # fmt: skip
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    check_work(estimate_paths(len(args.z_enter), args.n), "n", args.max_work)
    sol = wave_from_args(args)
    paths = particle_paths(sol, args.species, args.z_enter, args.x_start, args.n)
    data = {
        "structure": sol.structure,
        "species": args.species,
        "x_start": paths[0].x_start,
        "critical_heights": critical_heights(sol),
        "paths": [p.to_dict() for p in paths],
    }
    lines = [
        f"structure: {sol.structure}, {args.species} particles from x = {paths[0].x_start:.6g}"
    ]
    for p in paths:
        lines.append(
            f"  z_enter = {p.z_enter:.6g} -> z_exit = {p.z_exit:.6g}, "
            f"t = {p.recirculation_time:.6g}, regions = {'/'.join(p.regions)}"
        )
    emit(args, data, "\n".join(lines))
    return 0
