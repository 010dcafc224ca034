"""``segcore sweep``: a grid of problem parameters and resolutions, run on Dask.

Each grid point is one :func:`segcore.numerics.problems.run_problem` call, submitted to a
``dask.distributed`` cluster: a ``LocalCluster`` by default, or an existing scheduler with
``--scheduler ADDRESS``.  The result is a tidy table (one row per run: the parameters, ``n``,
``scheme`` and the measured ``runtime_s``, ``steps``, ``l1_error``, ``mass_drift``, ``min_phi``,
``max_phi``, ``structure``) written as CSV or Parquet; progress goes to stderr.

Grid values are comma lists or ``start:stop:count`` (evenly spaced), e.g.
``--grid gamma=0.35,0.9 --grid phi0=0.1:0.9:5 --n 100,200,400 --scheme godunov,muscl-mc``.

Every worker compiles the numba kernels once, when it joins (:func:`warm_kernels_plugin`),
so the grid points run the compiled code.  dask and pandas are imported here only (``pip install segcore[sweep]``); segcore itself needs
only numpy and scipy.
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
from typing import Any

import numpy as np

from ..budget import check_work, estimate_fv, estimate_sweep
from ..numerics.problems import PROBLEMS, run_problem
from ..numerics.schemes import DEFAULT_SCHEME, parse_scheme
from ..params import PARAMETERS, check_integer, check_number
from . import add_param, check_out_path
from .solve import add_problem_options, problem_kwargs

_GRID_KEYS = ("gamma", "Sr", "phi0", "psiA", "Phi", "Dr", "alpha", "Hup", "Hdown", "xi", "t", "r",
              "theta_max", "cfl")  # fmt: skip
_RESULT_KEYS = ("runtime_s", "steps", "l1_error", "mass_drift", "min_phi", "max_phi",
                "exact_time_s", "l1_steady", "structure", "backend")  # fmt: skip


#: The declaration of each swept name (its range is checked before any run).
_DECL = {"xi": "xi", "t": "t", **{k: k for k in _GRID_KEYS}}

#: Most points of one ``start:stop:count`` axis, and most runs of one sweep.
MAX_AXIS = 10_000
MAX_RUNS = 10_000


def check_range(name: str, vals: list[float]) -> None:
    """``ValueError`` naming ``--grid name`` and its range if a swept value lies outside it."""
    par = PARAMETERS[_DECL[name]]
    for v in vals:
        try:
            par.check(v)
        except ValueError:
            raise ValueError(
                f"--grid {name} values must be {par.range_text()}, got {v!r}"
            ) from None


def parse_values(name: str, text: str) -> list[float]:
    """``"a,b,c"`` or ``"start:stop:count"`` → list of floats (``ValueError`` names ``name``).

    The count of an axis is checked (at most :data:`MAX_AXIS`) before the values are made.
    """
    bad = ValueError(
        f"--grid {name} must be a comma list of finite numbers or start:stop:count "
        f"(count an integer in [1, {MAX_AXIS}]), got {text!r}"
    )
    try:
        if ":" in text:
            a, b, c = text.split(":")
            k = check_integer(f"--grid {name} count", float(c), 1, MAX_AXIS)
            lo, hi = check_number(name, float(a)), check_number(name, float(b))
            return [float(v) for v in np.linspace(lo, hi, k)]
        vals = [float(v) for v in text.split(",") if v.strip()]
        if not vals or len(vals) > MAX_AXIS or not all(math.isfinite(v) for v in vals):
            raise bad
        return vals
    except (ValueError, OverflowError):
        raise bad from None


def build_tasks(args: argparse.Namespace) -> list[dict[str, Any]]:
    """The list of run_problem keyword sets of the sweep (a Cartesian product)."""
    base = problem_kwargs(args)
    base.update(xi=args.xi, t=args.t)
    axes: dict[str, list[Any]] = {}
    for item in args.grid or []:
        if "=" not in item:
            raise ValueError(f"--grid must look like NAME=VALUES, got {item!r}")
        k, v = item.split("=", 1)
        if k not in _GRID_KEYS:
            raise ValueError(f"--grid NAME must be one of {', '.join(_GRID_KEYS)}, got {k!r}")
        axes[k] = parse_values(k, v)
        check_range(k, axes[k])
    n_par = PARAMETERS["n"]
    try:
        ns = [n_par.parse(v) for v in args.n.split(",")]
    except ValueError:
        raise ValueError(
            f"--n must be a comma list of integers {n_par.range_text()}, got {args.n!r}"
        ) from None
    schemes = args.scheme.split(",")
    for s in schemes:
        parse_scheme(s)
    axes["n"] = ns
    axes["scheme"] = schemes
    names = list(axes)
    runs = math.prod(len(v) for v in axes.values())
    if runs > MAX_RUNS:
        raise ValueError(f"--grid: {runs} runs exceed the limit of {MAX_RUNS} runs per sweep")
    tasks = []
    for combo in itertools.product(*(axes[k] for k in names)):
        kw = dict(base)
        kw.update(zip(names, combo, strict=True))
        tasks.append(kw)
    return tasks


def run_one(problem: str, kw: dict[str, Any]) -> dict[str, Any]:
    """One grid point → one tidy row (errors are recorded, not raised)."""
    row = {"problem": problem, **{k: v for k, v in kw.items() if v is not None}}
    try:
        out = run_problem(problem, **kw)
        row.update({k: out.get(k) for k in _RESULT_KEYS})
        row["error"] = None
    except ValueError as exc:
        row["error"] = str(exc)
    return row


def warm_kernels_plugin():
    """A ``dask.distributed`` worker plugin whose ``setup`` compiles (or loads from numba's
    cache) the kernels once per worker, before the worker runs any grid point."""
    from dask.distributed import WorkerPlugin

    class WarmKernels(WorkerPlugin):
        name = "segcore-warm-kernels"

        def setup(self, worker) -> None:
            from ..numerics.warm import warm

            warm()

    return WarmKernels()


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="parameter/resolution sweep on Dask, tidy CSV/Parquet out")
    p.add_argument("problem", choices=PROBLEMS)
    add_problem_options(p)
    p.add_argument("--grid", action="append", metavar="NAME=VALUES",
                   help="a swept parameter: comma list or start:stop:count (repeatable)")  # fmt: skip
    p.add_argument("--n", default="100,200,400", help="comma list of resolutions")
    p.add_argument("--scheme", default=DEFAULT_SCHEME, help="comma list of scheme names")
    add_param(p, "xi", help="downstream distance (inflow), in [0, 1e6]")
    add_param(p, "t", help="final time (shearbox, breaking-wave), in [0, 1e6]")
    p.add_argument("--out", required=True, help="output table, .csv or .parquet")
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    add_param(p, PARAMETERS["n"].replace(name="workers", default=2, bounds=(1, 64)),
              "--workers", help="LocalCluster workers, in [1, 64] (default 2)")  # fmt: skip
    p.add_argument("--threads", action="store_true",
                   help="LocalCluster with threads instead of processes")  # fmt: skip
    p.add_argument("--dry-run", action="store_true", dest="dry_run",
                   help="check everything, print the number of runs and the work, run nothing")  # fmt: skip
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def check_budget(problem: str, tasks: list[dict[str, Any]], max_work: float) -> float:
    """The summed work estimate of the runs (:mod:`segcore.budget`), checked against the limit."""
    per_run = []
    for kw in tasks:
        try:
            per_run.append(estimate_fv(problem, **kw))
        except ValueError:
            per_run.append(0.0)  # an invalid run fails quickly and is recorded as an error
    return check_work(estimate_sweep(per_run), "the sweep's grid, n, xi, t or cfl", max_work)


def run(args: argparse.Namespace) -> int:
    if not (args.out.endswith(".csv") or args.out.endswith(".parquet")):
        raise ValueError(f"--out must end in .csv or .parquet, got {args.out!r}")
    check_out_path(args.out)
    tasks = build_tasks(args)
    work = check_budget(args.problem, tasks, args.max_work)
    if args.dry_run:
        from . import emit

        data = {"runs": len(tasks), "work": work, "out": args.out}
        emit(args, data, f"{len(tasks)} runs, estimated work {work:.3g}; nothing run (--dry-run)")
        return 0
    try:
        import pandas as pd
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise SystemExit(
            f"segcore sweep needs dask[distributed] and pandas ({exc.name} is missing): "
            "pip install 'segcore[sweep]'"
        ) from None
    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1,
                               processes=not args.threads, dashboard_address=None)  # fmt: skip
        client = Client(cluster)
    rows = []
    try:
        client.register_plugin(warm_kernels_plugin())  # compile once per worker
        futures = client.map(run_one, [args.problem] * len(tasks), tasks, pure=False)
        for k, fut in enumerate(as_completed(futures), 1):
            rows.append(fut.result())
            print(f"sweep: {k}/{len(tasks)} runs done", file=sys.stderr, flush=True)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    df = pd.DataFrame(rows)
    order = [c for c in ("problem", "scheme", "n") if c in df.columns]
    df = df.sort_values(order + [c for c in _GRID_KEYS if c in df.columns and df[c].nunique() > 1])
    if args.out.endswith(".parquet"):
        df.to_parquet(args.out, index=False)
    else:
        df.to_csv(args.out, index=False)
    failed = int(df["error"].notna().sum())
    summary = f"wrote {len(df)} rows to {args.out} ({failed} failed)"
    from . import emit

    emit(args, {"rows": len(df), "failed": failed, "out": args.out}, summary)
    return 0
