"""``segcore fit``: fit the exact inflow solutions (part 2 §5–6) to a measured field.

``segcore fit homogeneous --data FILE.csv --profile SPEC [--family NAME|auto] [--json]`` fits
the flux parameter (γ of the cubic (3.4)), φ₀ and S_r; ``segcore fit graded …`` fits the flux
parameter, ψ_A and S_r.  ``--Dr fit`` adds the remixing number D_r (least squares on the
diffusive finite-volume march, :mod:`segcore.fit.diffusive`); ``--Dr VALUE`` fits the others
at a known D_r.  The CSV has a header naming ``x,z,phi`` (scaled downstream distance,
height, measured concentration); see ``docs/fit.md``.  Bad data exit with code 2 and one line.
"""

from __future__ import annotations

import argparse

from ..fit import MAX_BOOT, MAX_GRID, fit, load_csv
from ..fit.diffusive_model import check_dr
from ..fit.model import FIT_PROBLEMS
from ..flux import FLUXES
from ..params import PARAMETERS
from . import add_profile_option, emit


def _dr_option(text: str) -> float | str | None:
    """``--Dr``: ``fit`` or a value of the declared D_r (one line, exit 2, otherwise)."""
    try:
        return check_dr(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fit", help="fit gamma, the inflow and S_r to a measured field phi(x, z)")
    probs = p.add_subparsers(dest="problem", metavar="PROBLEM", parser_class=type(p))
    probs.required = True
    for name in FIT_PROBLEMS:
        q = probs.add_parser(name, help=f"fit the exact {name} inflow solution")
        q.add_argument("--data", required=True, help="CSV file with the columns x, z, phi")
        add_profile_option(q)
        q.add_argument(
            "--family", default="cubic", help=f"one of {', '.join(FLUXES)}, or auto (least AIC)"
        )
        q.add_argument(
            "--boot", type=int, default=200, help=f"bootstrap refits, 0 to {MAX_BOOT} (default 200)"
        )
        q.add_argument(
            "--grid", type=int, default=7, help=f"coarse lattice per axis, 2 to {MAX_GRID}"
        )
        q.add_argument("--seed", type=int, default=0, help="seed of the bootstrap noise")
        q.add_argument(
            "--Dr", type=_dr_option, default=None, metavar="fit|VALUE",
            help="diffusive remixing D_r: fit (a fourth parameter) or a known value "
            f"{PARAMETERS['Dr'].range_text()}; default 0 (the exact solution). With D_r the "
            "model is the finite-volume march and the intervals are profile likelihood "
            "(--boot 0: none)",
        )  # fmt: skip
        q.add_argument("--json", action="store_true")
        q.set_defaults(func=run)


def _fmt(d: dict) -> str:
    ci = d["ci95"]
    tail = "" if ci is None else f"   95 % CI [{ci[0]:.6g}, {ci[1]:.6g}]"
    return f"{d['value']:.6g}{tail}"


def run(args: argparse.Namespace) -> int:
    if args.family != "auto" and args.family not in FLUXES:
        raise ValueError(f"--family must be one of {', '.join(FLUXES)}, auto; got {args.family!r}")
    data = load_csv(args.data)
    res = fit(args.problem, data, args.profile, args.family, n_boot=args.boot,
              n_grid=args.grid, seed=args.seed, Dr=args.Dr)  # fmt: skip
    out = res.to_dict()
    lines = [
        f"fit of the {args.problem} inflow, {res.family} flux, profile {out['profile']}, "
        f"{res.n_data} measurements at {data.stations.size} stations",
    ]
    for k in res.params:
        sym = PARAMETERS[k].symbol if k in PARAMETERS else k
        fixed = "   (fixed)" if k == "Dr" and out.get("Dr_fixed") else ""
        lines.append(f"  {sym:4s} = {_fmt(out[k])}{fixed}")
    lines.append(f"  residual rms = {res.residual_rms:.4g}   AIC = {res.aic:.2f}")
    for c in out.get("candidates", []):
        vals = ", ".join(f"{k} = {v:.4g}" for k, v in c["params"].items())
        lines.append(f"  candidate {c['family']:10s} AIC = {c['aic']:9.2f}   {vals}")
    if "n_marches" in out:
        how = "no intervals" if res.ci95["Sr"] is None else "profile-likelihood intervals"
        lines.append(f"  {how}; {out['n_marches']} marches of "
                     f"{out['n_cells']} cells, {res.n_solves} exact solves, "
                     f"{res.runtime_s:.2f} s")  # fmt: skip
    else:
        lines.append(f"  {res.n_boot} bootstrap refits, {res.n_solves} exact solves, "
                     f"{res.runtime_s:.2f} s")  # fmt: skip
    emit(args, out, "\n".join(lines))
    return 0
