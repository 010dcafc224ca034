"""Coverage of the 95 % intervals of ``segcore.fit`` (Gajjar 2016, thesis, part 2 §5–6).

A simulation study: for each problem (homogeneous and normally graded inflow, cubic flux) one
true parameter set, a finite-volume field (:mod:`segcore.fit.synthetic`, a route independent
of the exact solutions the fit uses) sampled at four stations × 20 heights with the Bagnold
profile, and ``--n`` data sets made by adding Gaussian noise (σ = 0.03, clipped to [0, 1]).
Each data set is fitted with ``--boot`` parametric-bootstrap refits; the coverage of a
parameter is the fraction of data sets whose 95 % interval contains the truth (goal 90–98 %).
Both the profile-likelihood intervals (``ci95``, what the fit returns) and the normal
bootstrap intervals (``ci95_bootstrap``) of the same fits are scored; with ``--exact`` (the
default) the same noise is also added to the exact solution and fitted (point estimates), to
tell a bias of the estimator from one of the FV data.  Runs on a multiprocessing pool of
``--workers`` (1 or 2); the wall time, the load average and the median fit time are reported.

Run: ``python benchmarks/bench_fit_coverage.py [--n 100] [--boot 200] [--workers 1]``;
each finished fit is appended to ``fit_coverage_runs.jsonl`` at once, and
``--summarise FILE`` summarises the runs recorded so far; writes
``benchmarks/results/fit_coverage.{json,md}`` (``--out DIR`` elsewhere).
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from segcore.fit import fit  # noqa: E402
from segcore.fit.data import FitData  # noqa: E402
from segcore.fit.model import Model  # noqa: E402
from segcore.fit.synthetic import add_noise, fv_data  # noqa: E402
from segcore.profiles import parse_profile  # noqa: E402

SIGMA = 0.03
PROFILE = "bagnold"
Z = np.linspace(0.025, 0.975, 20)
#: problem → (true parameters, stations)
TRUTH = {
    "homogeneous": ({"gamma": 0.9, "phi0": 0.6, "Sr": 1.0}, [0.5, 1.0, 2.0, 3.0]),
    "graded": ({"gamma": 0.8, "psiA": 0.4, "Sr": 1.0}, [0.4, 0.8, 1.6, 2.4]),
}
N_CELLS = 800

_CLEAN: dict = {}
_EXACT: dict = {}


def _init(clean: dict, exact: dict) -> None:
    _CLEAN.update(clean)
    _EXACT.update(exact)


def _exact_field(problem: str, clean) -> FitData:
    """The exact solution the fit evaluates, at the data's (x, z): the control for the bias."""
    model = Model(problem, "cubic", parse_profile(PROFILE), x_max=float(clean.x.max()))
    phi = model.predict(TRUTH[problem][0], clean.x, clean.z)
    return FitData(clean.x, clean.z, np.clip(phi, 0.0, 1.0), "synthetic (exact)")


def _one(task: tuple[str, int, int]) -> dict:
    problem, i, n_boot = task
    truth, _ = TRUTH[problem]
    data = add_noise(_CLEAN[problem], SIGMA, np.random.default_rng(1000 + i))
    res = fit(problem, data, PROFILE, "cubic", n_boot=n_boot, seed=i)
    out = {"problem": problem, "i": i, "residual_rms": res.residual_rms, "interval": "profile",
           "runtime_s": res.runtime_s, "n_solves": res.n_solves}  # fmt: skip
    for k, v in truth.items():
        lo, hi = res.ci95[k]  # type: ignore[misc]
        blo, bhi = res.ci95_bootstrap[k]  # type: ignore[misc]
        out[k] = {"value": res.params[k], "ci95": [lo, hi], "covered": bool(lo <= v <= hi),
                  "ci95_boot": [blo, bhi], "covered_boot": bool(blo <= v <= bhi)}  # fmt: skip
    if problem in _EXACT:  # the same noise on the exact field: is the bias the data's?
        ex = add_noise(_EXACT[problem], SIGMA, np.random.default_rng(1000 + i))
        out["exact_data"] = fit(problem, ex, PROFILE, "cubic", n_boot=0).params
    return out


def _sd_ratio(rs: list[dict], k: str, key: str, f) -> float:
    """Mean interval half-width / 1.96 over the sd of the estimates (internal coordinates)."""
    vals = np.array([f(r[k]["value"]) for r in rs])
    sd = np.array([f(r[k][key][1]) - f(r[k][key][0]) for r in rs]) / 3.92
    return float(np.mean(sd) / vals.std(ddof=1))


def summarise(rows: list[dict], problems: list[str]) -> dict:
    summary = {}
    for problem in problems:
        truth = TRUTH[problem][0]
        rs = [r for r in rows if r["problem"] == problem]
        per = {}
        for k, v in truth.items():
            f = np.log10 if k == "Sr" else (lambda a: a)
            vals = np.array([r[k]["value"] for r in rs])
            ex = [r["exact_data"][k] for r in rs if "exact_data" in r]
            p = float(np.mean([r[k]["covered"] for r in rs]))
            pb = float(np.mean([r[k]["covered_boot"] for r in rs]))
            per[k] = {
                "truth": v, "coverage": p, "mc_se": math.sqrt(p * (1 - p) / len(rs)),
                "coverage_bootstrap": pb,
                "mean": float(vals.mean()), "sd": float(vals.std(ddof=1)),
                "mean_exact_data": float(np.mean(ex)) if ex else float("nan"),
                "median_width": float(np.median([r[k]["ci95"][1] - r[k]["ci95"][0] for r in rs])),
                "sd_ratio": _sd_ratio(rs, k, "ci95", f),
                "sd_ratio_bootstrap": _sd_ratio(rs, k, "ci95_boot", f),
            }  # fmt: skip
        times = [r["runtime_s"] for r in rs]
        summary[problem] = {"n": len(rs), "params": per,
                            "median_fit_s": float(np.median(times)) if times else float("nan")}  # fmt: skip
    return summary


def write(summary: dict, meta: dict, rows: list[dict], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "fit_coverage.json").write_text(
        json.dumps({"meta": meta, "summary": summary, "runs": rows}, indent=1) + "\n"
    )
    times = ", ".join(f"{p} {s['median_fit_s']:.1f} s" for p, s in summary.items())
    lines = [
        "# Coverage of the 95 % intervals of `segcore fit`",
        "",
        f"Data sets fitted per problem: {meta['n_done']} (of {meta['n_planned']} planned), "
        f"σ = {SIGMA}, {meta['n_boot']} bootstrap refits, {meta['workers']} workers, "
        f"wall time {meta['wall_s']:.0f} s, load average {meta['load']}. "
        f"Median fit time (wall, one process): {times}.",
        "",
        "Profile: the profile-likelihood intervals `ci95` (F threshold); bootstrap: the normal "
        "bootstrap intervals `ci95_bootstrap` of the same fits. Width ratio: mean interval "
        "half-width / 1.96 over the sd of the estimates (internal coordinates, log10 S_r). "
        "Mean estimate (exact data): the same noise on the exact solution instead of the FV field.",
        "",
        "| problem | parameter | truth | coverage (profile) | MC s.e. | coverage (bootstrap) "
        "| mean estimate | mean estimate (exact data) | sd | median CI width (profile) "
        "| width ratio (profile) | width ratio (bootstrap) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for problem, s in summary.items():
        for k, d in s["params"].items():
            lines.append(
                f"| {problem} | {k} | {d['truth']:g} | {100 * d['coverage']:.0f} % | "
                f"{100 * d['mc_se']:.1f} % | {100 * d['coverage_bootstrap']:.0f} % | "
                f"{d['mean']:.4f} | {d['mean_exact_data']:.4f} | {d['sd']:.4f} | "
                f"{d['median_width']:.4f} | {d['sd_ratio']:.2f} | {d['sd_ratio_bootstrap']:.2f} |"
            )
    (out / "fit_coverage.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100, help="data sets per problem")
    ap.add_argument("--boot", type=int, default=200, help="bootstrap refits per fit")
    ap.add_argument("--workers", type=int, default=1, choices=(1, 2))
    ap.add_argument("--problems", default="homogeneous,graded")
    ap.add_argument("--exact", action=argparse.BooleanOptionalAction, default=True,
                    help="also fit the same noise on the exact field (point estimates)")  # fmt: skip
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    ap.add_argument("--summarise", type=Path, default=None,
                    help="only summarise the runs recorded so far in this JSON-lines file")  # fmt: skip
    a = ap.parse_args(argv)
    problems = [p for p in a.problems.split(",") if p]
    log = a.out / "fit_coverage_runs.jsonl" if a.summarise is None else a.summarise
    if a.summarise is None:
        print("load average at start:", " ".join(f"{v:.2f}" for v in os.getloadavg()))
        t0 = time.perf_counter()
        clean = {p: fv_data(p, TRUTH[p][0], "cubic", TRUTH[p][1], Z, PROFILE, N_CELLS)
                 for p in problems}  # fmt: skip
        exact = {p: _exact_field(p, clean[p]) for p in problems} if a.exact else {}
        tasks = [(p, i, a.boot) for i in range(a.n) for p in problems]  # interleaved
        a.out.mkdir(parents=True, exist_ok=True)
        with (
            mp.get_context("fork").Pool(
                a.workers, initializer=_init, initargs=(clean, exact)
            ) as pool,
            log.open("w") as fh,
        ):
            for row in pool.imap_unordered(_one, tasks):
                row["elapsed_s"] = time.perf_counter() - t0
                fh.write(json.dumps(row) + "\n")
                fh.flush()
    rows = [json.loads(line) for line in log.read_text().splitlines() if line.strip()]
    n_done = {p: sum(r["problem"] == p for r in rows) for p in problems}
    meta = {
        "n": min(n_done.values()), "n_done": n_done, "n_planned": a.n, "n_boot": a.boot,
        "workers": a.workers, "sigma": SIGMA, "profile": PROFILE, "n_cells": N_CELLS,
        "stations": {p: TRUTH[p][1] for p in problems}, "n_z": int(Z.size),
        "wall_s": max((r["elapsed_s"] for r in rows), default=0.0),
        "load": " ".join(f"{v:.2f}" for v in os.getloadavg()),
    }  # fmt: skip
    write(summarise(rows, problems), meta, rows, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
