"""The ``segcore`` command line: one subcommand per problem, JSON output with ``--json``.

Each subcommand lives in its own module of this package and exposes
``register(subparsers) -> None``; the module names are listed in :data:`COMMAND_MODULES`.
Options are typed from the declarations of :mod:`segcore.params` (:func:`add_param`): a bad
value exits 2 with one line naming the option and its range before anything runs.  Bad input
found later raises ``ValueError`` inside the handlers; :func:`main` turns it into one line on
stderr and exit code 2, as it does for an unwritable output (a closed pipe, a full disk:
``OSError``) and for a numerical failure.  An unexpected internal error gives one line and
exit code 70 (``EX_SOFTWARE``); no path prints a traceback.

A negative number in any notation may follow an option (``--at-x -1e-2``): :func:`main`
joins it to its option (``--at-x=-1e-2``) before parsing.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import json
import math
import os
import re
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from ..budget import DEFAULT_MAX_WORK
from ..params import PARAMETERS, Param
from ..solution import jsonable

__all__ = [
    "main",
    "build_parser",
    "emit",
    "add_flux_options",
    "add_param",
    "flux_from_args",
    "add_max_work",
    "param_type",
    "check_out_path",
    "EXIT_USAGE",
    "EXIT_INTERNAL",
    "add_profile_option",
    "add_profile_output",
    "add_common_tail",
    "fmt_value",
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


#: Exit code of bad input, an unwritable output and a refused computation.
EXIT_USAGE = 2
#: Exit code of an unexpected internal error (``EX_SOFTWARE`` of sysexits.h).
EXIT_INTERNAL = 70

_NEGATIVE = re.compile(r"^-(\d|\.\d|inf|nan|infinity)", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # argparse exits 2 already; keep one clear line
        self.exit(2, f"{self.prog}: error: {message}\n")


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


def param_type(param: Param, name: str | None = None) -> Callable[[str], Any]:
    """An argparse ``type`` parsing with :meth:`Param.parse` (one-line errors, exit 2)."""
    p = param if name is None else param.replace(name=name)

    def parse(text: str) -> Any:
        try:
            return p.parse(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = p.name  # argparse names the type in some messages
    parse.param = p  # type: ignore[attr-defined]  # the declaration, for tests and docs
    return parse


def add_param(
    p: argparse.ArgumentParser | argparse._ArgumentGroup,
    param: Param | str,
    *flags: str,
    name: str | None = None,
    help: str | None = None,
    **kw: Any,
) -> argparse.Action:
    """Add the option of a declared parameter; its ``type`` is :meth:`Param.parse`.

    Parameters
    ----------
    p : parser or argument group
    param : Param or str
        The declaration, or its key in :data:`segcore.params.PARAMETERS`.
    *flags : str
        The option strings (default ``--<param.name>``).
    name : str, optional
        The name in error messages (default: the option without dashes).
    help : str, optional
        Help text (default: the declaration's label and range).
    **kw
        Passed to ``add_argument`` (``default``, ``required``, ``nargs``, ``dest``…); the
        default is the declaration's default.
    """
    par = PARAMETERS[param] if isinstance(param, str) else param
    flags = flags or (f"--{par.name}",)
    shown = name or kw.get("dest") or flags[0].lstrip("-")
    kw.setdefault("default", par.default)
    if help is None:
        help = f"{par.label or par.name}, {par.range_text()}"
        if par.unit:
            help += f" {par.unit}"
        if par.default is not None:
            shown_default = f"{par.default:g}" if par.kind in ("number", "integer") else par.default
            help += f"; default {shown_default}"
    return p.add_argument(*flags, type=param_type(par, shown), help=help, **kw)


def add_max_work(p: argparse.ArgumentParser) -> None:
    """The ``--max-work`` option: the work limit of :mod:`segcore.budget`."""
    add_param(p, "max_work", "--max-work", dest="max_work", default=DEFAULT_MAX_WORK,
              help=f"limit of the estimated work (default {DEFAULT_MAX_WORK:.0e}; "
              "see docs/limits.md)")  # fmt: skip


def check_out_path(path: str, name: str = "out") -> str:
    """``path`` if a file can be written there, else ``ValueError`` (checked before any run)."""
    if not path:
        raise ValueError(f"--{name} must be a file path, got an empty string")
    if os.path.isdir(path):
        raise ValueError(f"--{name} must be a file path, got the directory {path!r}")
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise ValueError(f"--{name}: the directory {parent!r} does not exist")
    target = path if os.path.exists(path) else parent
    if not os.access(target, os.W_OK):
        raise ValueError(f"--{name}: {path!r} is not writable")
    return path


def add_flux_options(p: argparse.ArgumentParser) -> None:
    """The shared ``--family`` and ``--r`` options of the subcommands that take a flux."""
    add_param(p, "family", help=f"flux family: one of {', '.join(PARAMETERS['family'].choices)}")
    add_param(p, "r", default=None)


def flux_from_args(args: argparse.Namespace, gamma: float | None = None,
                   gamma_name: str = "gamma") -> Any:  # fmt: skip
    """The flux of ``--family``, ``--gamma`` (or ``--kappa``) and ``--r`` (one resolver).

    A parameter the family does not take is an error naming the ones it takes, with ranges.
    """
    from ..flux import family_params, resolve_flux

    takes = family_params(args.family)
    given = {"gamma": gamma, "r": getattr(args, "r", None)}
    extra = [k for k, v in given.items() if v is not None and k not in takes]
    if extra:
        opt = {"gamma": gamma_name}
        need = (
            ", ".join(f"--{opt.get(k, k)} {PARAMETERS[k].range_text()}" for k in takes)
            or "no parameters"
        )
        got = ", ".join(f"--{opt.get(k, k)}" for k in extra)
        raise ValueError(f"flux family {args.family!r} takes {need}; got {got}")
    return resolve_flux(gamma, family=args.family, r=given["r"], name=gamma_name)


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


def add_common_tail(p: argparse.ArgumentParser, run: Callable[[argparse.Namespace], int]) -> None:
    """The closing ``--max-work`` and ``--json`` options, and ``run`` as the handler."""
    add_max_work(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def fmt_value(v: float | None) -> str:
    """A value of the readable summary, ``undefined`` for ``None``."""
    return "undefined" if v is None else f"{v:.10g}"


def _finite_check(obj: Any, path: str = "result") -> None:
    """``ValueError`` if ``obj`` holds a NaN (an infinity is a meaningful value: JSON null)."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            _finite_check(v, f"{path}.{k}")
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            _finite_check(v, path)
    elif isinstance(obj, float) and math.isnan(obj):
        raise ValueError(f"{path} is not a number (NaN) for these parameters")
    elif hasattr(obj, "dtype") and getattr(obj.dtype, "kind", "") == "f":
        import numpy as np

        if np.isnan(obj).any():
            raise ValueError(f"{path} is not a number (NaN) for these parameters")


def emit(args: argparse.Namespace, data: dict[str, Any], summary: str) -> None:
    """Print ``data`` as JSON when ``--json`` was given, else the readable ``summary``.

    Raises ``ValueError`` if the result holds a NaN: a non-finite result is an error.
    """
    _finite_check(data)
    if getattr(args, "json", False):
        print(json.dumps(jsonable(data), allow_nan=False))
    else:
        print(summary)
    sys.stdout.flush()  # a full disk or a closed pipe is reported here, by main


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """``["--at-x", "-1e-2"]`` → ``["--at-x=-1e-2"]``: argparse would take ``-1e-2`` for an option."""
    out: list[str] = []
    for a in argv:
        prev = out[-1] if out else ""
        if _NEGATIVE.match(a) and prev.startswith("--") and "=" not in prev and prev != "--":
            out[-1] = f"{prev}={a}"
        else:
            out.append(a)
    return out


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush cannot fail again."""
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)
    except (OSError, ValueError, AttributeError):  # not a real file (captured in tests)
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (2 on bad input, 70 on an internal error)."""
    parser = build_parser()
    try:
        args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else argv))
    except SystemExit as exc:  # --help, --version (0) or a bad option (2, one line printed)
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    where = f"segcore {args.command}: error:"
    import numpy as np

    try:
        # no floating-point warnings on stderr: a NaN result is refused by emit instead
        with np.errstate(all="ignore"):
            return int(args.func(args) or 0)
    except ValueError as exc:
        print(f"{where} {exc}", file=sys.stderr)
    except BrokenPipeError:
        _silence_stdout()
        print(f"{where} output closed (broken pipe)", file=sys.stderr)
    except OSError as exc:
        if exc.errno in (errno.ENOSPC, errno.EPIPE):
            _silence_stdout()
        print(f"{where} {exc.strerror or exc} ({exc.filename or 'output'})", file=sys.stderr)
    except (ArithmeticError, MemoryError) as exc:
        print(f"{where} numerical failure for these parameters ({type(exc).__name__})",
              file=sys.stderr)  # fmt: skip
    except Exception as exc:  # noqa: BLE001 - one line, never a traceback
        print(f"{where} internal error, please report: {type(exc).__name__}: {exc}",
              file=sys.stderr)  # fmt: skip
        return EXIT_INTERNAL
    return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
