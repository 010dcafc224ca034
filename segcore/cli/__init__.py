"""The ``segcore`` command line: one subcommand per problem, JSON output with ``--json``.

Each subcommand lives in its own module of this package and exposes
``register(subparsers) -> None``; the module names are listed in :data:`COMMAND_MODULES`.
Bad input raises ``ValueError`` inside the handlers; :func:`main` turns it into one line on
stderr that names the parameter and its valid range, and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from collections.abc import Sequence
from typing import Any

from ..solution import jsonable

__all__ = [
    "main",
    "build_parser",
    "emit",
    "add_flux_options",
    "add_profile_option",
    "add_profile_output",
    "COMMAND_MODULES",
]

#: Subcommand modules (each one registers its own subparsers).
COMMAND_MODULES = [
    "flux",
    "homogeneous",
    "graded",
    "shearbox",
    "map",
    "breaking_wave",
    "paths",
    "solve",
    "sweep",
    "cone",
    "fit",
]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 already; keep one clear line
        self.exit(2, f"segcore: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every available subcommand."""
    p = _Parser(prog="segcore", description="Exact and numerical particle-size segregation.")
    p.add_argument("--version", action="version", version="segcore " + _version())
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        try:
            mod = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:  # a subcommand module not shipped yet
            if exc.name == f"{__name__}.{name}":
                continue
            raise
        mod.register(sub)
    return p


def _version() -> str:
    from .. import __version__

    return __version__


def add_flux_options(p: argparse.ArgumentParser) -> None:
    """The shared ``--family`` and ``--r`` options of the subcommands that take a flux."""
    from ..flux import FLUXES

    p.add_argument("--family", default="cubic", help=f"one of {', '.join(sorted(FLUXES))}")
    p.add_argument("--r", type=float, default=None, help="Tunuguntla ratio r in [1, 100]")


def add_profile_option(p: argparse.ArgumentParser, default: str | None = "plug") -> None:
    """The shared ``--profile`` option (4.2): plug, bagnold, linear:ALPHA, exponential:BETA."""
    p.add_argument(
        "--profile", default=default, help="plug | bagnold | linear:ALPHA | exponential:BETA"
    )


def add_profile_output(
    sol: Any, xi: float, n: int, prof: Any, data: dict[str, Any], lines: list[str]
) -> None:
    """Add φ(ψ) at ``xi`` on ``n`` points even in ψ, with z(ψ) of ``prof``, to the outputs."""
    pd = sol.profile_at(xi, n, prof)
    data["profile"] = {"xi": pd["xi"], "psi": pd["psi"], "z": pd["z"], "phi": pd["phi"]}
    lines.append(f"  profile at xi = {xi:g} ({prof.spec()}):")
    lines += [
        f"    psi = {a:.6f}  z = {b:.6f}  phi = {c:.6f}"
        for a, b, c in zip(pd["psi"], pd["z"], pd["phi"], strict=True)
    ]


def emit(args: argparse.Namespace, data: dict[str, Any], summary: str) -> None:
    """Print ``data`` as JSON when ``--json`` was given, else the readable ``summary``."""
    if getattr(args, "json", False):
        print(json.dumps(jsonable(data), allow_nan=False))
    else:
        print(summary)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (2 on bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:
        print(f"segcore {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
