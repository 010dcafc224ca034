"""Work-precision benchmark: CPU time against L1 error, segcore's schemes against PyClaw.

For the named problems — homogeneous inflow in its three structures and normally graded
inflow in its three (part 2 §5–6), plus the shear box (part 3 (3.2)) — sweep the resolution
and record, in the same run and on the same machine:

- segcore's ξ-march (first-order Godunov, MUSCL van Leer and MC with SSP-RK2, and the
  one-step MUSCL–Hancock with minmod);
- PyClaw's classic solver (clawpack) with a Python Riemann solver for f = −S_r F: f-waves whose
  fluctuations come from the exact Godunov flux, A⁻ΔQ = G − f(q_l), A⁺ΔQ = f(q_r) − G, the
  chord speed, the MC limiter, ghost states 1 below and 0 above;
- the exact solution (build the Solution and evaluate it at the N cell centres).

CPU time is ``time.process_time`` of the solve only (median of ``--repeat`` runs for small
N).  PyClaw has no implicit diffusion, so the shear box (D_r > 0) is run by segcore only.
Results: ``benchmarks/results/work_precision.csv`` and ``.json`` (medians and ratios at equal
error) and the diagrams ``static/work_precision_inflow.png``, ``static/work_precision_shearbox.png``.

    pip install -e .[bench]
    python benchmarks/work_precision.py [--nmax 3200] [--repeat 3]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import statistics
import sys
import time

import numpy as np

from segcore.flux import CubicFlux
from segcore.numerics.march import inflow_cells, march_xi
from segcore.numerics.problems import exact_inflow
from segcore.numerics.reference import cell_mean, l1_error, steady_profile_cells
from segcore.numerics.shearbox import box_height, solve_shearbox
from segcore.numerics.warm import warm

CASES = [
    ("homogeneous", "three-shock", dict(gamma=0.35, value=0.5, Sr=1.0, xi=0.6)),
    ("homogeneous", "semi-shock-fan", dict(gamma=0.9, value=0.4, Sr=1.0, xi=1.5)),
    ("homogeneous", "fan", dict(gamma=0.9, value=0.8, Sr=0.5, xi=4.0)),
    ("graded", "convex", dict(gamma=0.35, value=0.5, Sr=1.0, xi=1.0)),
    ("graded", "nonconvex-shock", dict(gamma=0.65, value=0.5, Sr=1.0, xi=1.2)),
    ("graded", "nonconvex-semi-shock", dict(gamma=0.9, value=0.5, Sr=1.0, xi=2.0)),
]
OURS = ["godunov", "muscl-vanleer", "muscl-mc", "hancock-minmod"]


# -- PyClaw -----------------------------------------------------------------------------
def pyclaw_march(
    flux, Sr: float, phi0: np.ndarray, xi_end: float, limiter: str = "MC", split: str = "godunov"
):
    """March with PyClaw classic (Python kernel, f-wave Riemann solver).

    ``split="godunov"``: A⁻ΔQ = G − f(q_l), A⁺ΔQ = f(q_r) − G with the exact Godunov flux G;
    ``split="roe"``: the plain f-wave split by the sign of the chord speed (no entropy fix).
    """
    from clawpack import pyclaw

    from segcore.numerics.godunov import GodunovKernel

    kern = GodunovKernel(flux, Sr)

    def f(q):
        return -Sr * flux.F(q)

    def rp(q_l, q_r, aux_l, aux_r, problem_data):
        ql, qr = q_l[0], q_r[0]
        G = kern(ql, qr)
        fl, fr = f(ql), f(qr)
        dq = qr - ql
        small = np.abs(dq) < 1e-14
        s = np.where(small, -Sr * flux.dF(0.5 * (ql + qr)), (fr - fl) / np.where(small, 1.0, dq))
        Z = fr - fl
        if split == "roe":
            G = np.where(s < 0.0, fr, fl)
        return Z[None, None, :], s[None, :], (G - fl)[None, :], (fr - G)[None, :]

    def bc_lower(state, dim, t, qbc, auxbc, num_ghost):
        qbc[0, :num_ghost] = 1.0  # pure small particles below ψ = 0

    def bc_upper(state, dim, t, qbc, auxbc, num_ghost):
        qbc[0, -num_ghost:] = 0.0  # pure large particles above ψ = 1

    solver = pyclaw.ClawSolver1D(rp)
    solver.kernel_language = "Python"
    solver.num_eqn, solver.num_waves = 1, 1
    solver.fwave = True
    solver.limiters = getattr(pyclaw.limiters.tvd, limiter)
    solver.bc_lower[0] = pyclaw.BC.custom
    solver.bc_upper[0] = pyclaw.BC.custom
    solver.user_bc_lower, solver.user_bc_upper = bc_lower, bc_upper
    solver.cfl_max, solver.cfl_desired = 1.0, 0.9
    solver.max_steps = 10**8
    x = pyclaw.Dimension(0.0, 1.0, phi0.size, name="psi")
    domain = pyclaw.Domain([x])
    state = pyclaw.State(domain, 1)
    state.q[0, :] = phi0
    claw = pyclaw.Controller()
    claw.solution = pyclaw.Solution(state, domain)
    claw.solver = solver
    claw.tfinal, claw.num_output_times = xi_end, 1
    claw.keep_copy, claw.output_format, claw.verbosity = True, None, 0
    t0 = time.process_time()
    claw.run()
    cpu = time.process_time() - t0
    return np.array(claw.frames[-1].q[0]), cpu, int(solver.status["numsteps"])


# -- helpers ----------------------------------------------------------------------------
def timed(fn, repeat):
    runs = [fn() for _ in range(repeat)]
    return runs[-1][0], statistics.median(r[1] for r in runs), runs[-1][2]


def ours_march(flux, Sr, phi0, xi, scheme):
    t0 = time.process_time()
    r = march_xi(flux, Sr, phi0, xi, scheme)
    return r.phi, time.process_time() - t0, r.steps


def exact_profile_time(problem, value, Sr, flux, xi, n, repeat):
    def once():
        t0 = time.process_time()
        sol = exact_inflow(problem, value, Sr, flux)
        sol.phi(xi, (np.arange(n) + 0.5) / n)
        return None, time.process_time() - t0, 0

    return timed(once, repeat)[1]


def time_to_reach(rows, method, target):
    """Least CPU time among the runs of ``method`` with L1 ≤ target (None if none)."""
    ok = [r["cpu_s"] for r in rows if r["method"] == method and r["l1_error"] <= target]
    return min(ok) if ok else None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nmax", type=int, default=3200)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--static", default="static")
    ap.add_argument("--no-pyclaw", action="store_true")
    ap.add_argument("--keep-log", action="store_true", help="keep clawpack's pyclaw.log")
    ap.add_argument("--only", choices=[c[1] for c in CASES],
                    help="measure one inflow structure only (no shear box), into "
                         "work_precision_<structure>.csv/.json")  # fmt: skip
    ap.add_argument("--replot", action="store_true",
                    help="redraw the diagrams and the summary from the stored CSV only")  # fmt: skip
    args = ap.parse_args(argv)
    if args.replot:
        return replot(args)
    warm()  # compile (or load) the numba kernels before any timing
    rows: list[dict] = []
    if args.only:
        return only(args)
    for problem, structure, p in CASES:
        rows += measure_case(problem, structure, p, args)
        _write(rows, args.out)  # keep what is measured so far
    # the shear box: segcore only (PyClaw's classic solver has no implicit diffusion)
    H = box_height()
    flux, Sr, Dr, Phi, T = CubicFlux(0.89), 0.03, 0.03 / 29.6, 0.5, 2500.0
    for n in (20, 40, 80, 160):
        ref = steady_profile_cells(flux, Sr, Dr, Phi, H, n)
        for scheme in OURS:
            t0 = time.process_time()
            r = solve_shearbox(flux, Sr, Dr, Phi, T, n, scheme=scheme)
            cpu = time.process_time() - t0
            rows.append({"problem": "shearbox", "structure": "steady", "method": scheme, "n": n,
                         "cpu_s": cpu, "l1_error": l1_error(r.phi, ref, H), "steps": r.steps,
                         "mass_drift": abs(r.mass_drift), "min_phi": r.min_phi,
                         "max_phi": r.max_phi, "exact_cpu_s": None, "repeats": 1})  # fmt: skip
            print(f"shearbox {scheme:16s} n={n:5d} L1={rows[-1]['l1_error']:.3e} cpu={cpu:.3f}s",
                  file=sys.stderr, flush=True)  # fmt: skip
    _write(rows, args.out)
    summary = summarise(rows)
    with open(os.path.join(args.out, "work_precision.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    plot(rows, args.static)
    print(json.dumps(summary, indent=1))
    if os.path.exists("pyclaw.log") and not args.keep_log:
        os.remove("pyclaw.log")  # written by clawpack's logger on import
    return 0


def measure_case(problem: str, structure: str, p: dict, args: argparse.Namespace) -> list[dict]:
    """Rows (method, N, CPU time, L1 error) of one inflow structure, N = 50, 100, … ≤ nmax."""
    rows: list[dict] = []
    flux = CubicFlux(p["gamma"])
    n = 50
    while n <= args.nmax:
        rep = args.repeat if n <= 800 else 1
        phi0 = inflow_cells(problem, p["value"], n)
        sol = exact_inflow(problem, p["value"], p["Sr"], flux)
        Sr, xi = p["Sr"], p["xi"]
        ref = cell_mean(lambda s, sol=sol, xi=xi: sol.phi(xi, s), n, 0.0, 1.0)
        t_ex = exact_profile_time(problem, p["value"], Sr, flux, xi, n, rep)
        args_ = (flux, Sr, phi0, xi)
        methods = [(s, lambda s=s, a=args_: ours_march(*a, s)) for s in OURS]
        if not args.no_pyclaw:
            methods.append(("pyclaw-fwave-mc", lambda a=args_: pyclaw_march(*a)))
        for name, fn in methods:
            phi, cpu, steps = timed(fn, rep)
            row = {"problem": problem, "structure": structure, "method": name, "n": n,
                   "cpu_s": cpu, "l1_error": l1_error(phi, ref), "steps": steps,
                   "mass_drift": float(abs(phi.mean() - phi0.mean())),
                   "min_phi": float(phi.min()), "max_phi": float(phi.max()),
                   "exact_cpu_s": t_ex, "repeats": rep}  # fmt: skip
            rows.append(row)
            print(f"{structure:22s} {name:16s} n={n:5d} L1={row['l1_error']:.3e} "
                  f"cpu={cpu:.3f}s", file=sys.stderr, flush=True)  # fmt: skip
        n *= 2
    return rows


def only(args: argparse.Namespace) -> int:
    """``--only STRUCTURE``: one inflow structure, its own CSV and summary."""
    problem, structure, p = next(c for c in CASES if c[1] == args.only)
    rows = measure_case(problem, structure, p, args)
    os.makedirs(args.out, exist_ok=True)
    stem = os.path.join(args.out, f"work_precision_{structure}")
    with open(stem + ".csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    summary = {k: v for k, v in summarise(rows).items() if k == structure}
    with open(stem + ".json", "w") as fh:
        json.dump(summary, fh, indent=1)
    print(json.dumps(summary, indent=1))
    if os.path.exists("pyclaw.log") and not args.keep_log:
        os.remove("pyclaw.log")
    return 0


def replot(args: argparse.Namespace) -> int:
    """Summary and diagrams from ``work_precision.csv`` (no new measurements)."""
    with open(os.path.join(args.out, "work_precision.csv"), newline="") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        r["n"] = int(r["n"])
        for k in ("cpu_s", "l1_error", "exact_cpu_s"):
            r[k] = float(r[k]) if r[k] not in ("", "None") else None
    summary = summarise(rows)
    with open(os.path.join(args.out, "work_precision.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    plot(rows, args.static)
    print(json.dumps(summary, indent=1))
    return 0


def _write(rows: list[dict], out: str) -> None:
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "work_precision.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def summarise(rows: list[dict]) -> dict:
    out: dict = {}
    for _, structure, _ in CASES:
        rs = [r for r in rows if r["structure"] == structure]
        if not rs:
            continue
        d: dict = {}
        for target in (1e-3, 3e-4, 1e-4):
            key = f"{target:g}"
            best = {m: time_to_reach(rs, m, target) for m in OURS + ["pyclaw-fwave-mc"]}
            ours = [v for k, v in best.items() if k in OURS and v is not None]
            t_ours = min(ours) if ours else None
            t_claw = best["pyclaw-fwave-mc"]
            d[key] = {
                "cpu_s": best,
                "best_ours_s": t_ours,
                "ratio_ours_over_pyclaw": None if not (t_ours and t_claw) else t_ours / t_claw,
            }
        ex = [r["exact_cpu_s"] for r in rs if r["method"] == OURS[0]]
        d["exact_cpu_s_median"] = statistics.median(ex)
        t1 = d["0.001"]["best_ours_s"]
        d["fv_over_exact_at_1e-3"] = None if t1 is None else t1 / d["exact_cpu_s_median"]
        claw = sorted((r["n"], r["l1_error"]) for r in rs if r["method"] == "pyclaw-fwave-mc")
        d["pyclaw_l1_by_n"] = claw
        out[structure] = d
    return out


def plot(rows: list[dict], static: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(static, exist_ok=True)
    style = {"godunov": "C0o-", "muscl-vanleer": "C1s-", "muscl-mc": "C2^-",
             "hancock-minmod": "C4d-", "pyclaw-fwave-mc": "C3x--"}  # fmt: skip
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5), constrained_layout=True)
    for ax, (problem, structure, _) in zip(axes.ravel(), CASES, strict=True):
        rs = [r for r in rows if r["structure"] == structure]
        for m, st in style.items():
            pts = sorted((r["n"], r["l1_error"], r["cpu_s"]) for r in rs if r["method"] == m)
            if pts:  # joined in the order of the resolution N
                ax.loglog([a for _, a, _ in pts], [b for _, _, b in pts], st, label=m, ms=4)
        ex = statistics.median(r["exact_cpu_s"] for r in rs if r["method"] == "godunov")
        ax.axhline(ex, color="k", lw=0.8, ls=":", label="exact solution")
        ax.axvline(1e-3, color="0.6", lw=0.6)
        ax.set_title(f"{problem}: {structure}", fontsize=10)
        ax.set_xlabel("L1 error")
        ax.set_ylabel("CPU time [s]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Work-precision: segcore ξ-march vs PyClaw classic (f-wave, MC limiter)")
    fig.savefig(os.path.join(static, "work_precision_inflow.png"), dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(5.5, 4.2), constrained_layout=True)
    rs = [r for r in rows if r["problem"] == "shearbox"]
    for m in OURS:
        pts = sorted((r["n"], r["l1_error"], r["cpu_s"]) for r in rs if r["method"] == m)
        ax.loglog([a for _, a, _ in pts], [b for _, _, b in pts], style[m], label=m, ms=4)
    ax.set_xlabel("L1 error to the steady profile (3.14)")
    ax.set_ylabel("CPU time to t̂ = 2500 [s]")
    ax.set_title("Shear box, κ = 0.89, S_r/D_r = 29.6")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(os.path.join(static, "work_precision_shearbox.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
