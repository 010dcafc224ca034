"""Coverage of the 95 % intervals of ``segcore.fit`` (Gajjar 2016, thesis, part 2 §5–6).

A simulation study: for each problem (homogeneous and normally graded inflow, cubic flux) one
true parameter set, a finite-volume field (:mod:`segcore.fit.synthetic`, a route independent
of the exact solutions the fit uses) sampled at four stations × 20 heights with the Bagnold
profile, and ``--n`` data sets made by adding Gaussian noise (σ = 0.03, clipped to [0, 1]).
Each data set is fitted with ``--boot`` parametric-bootstrap refits; the coverage of a
parameter is the fraction of data sets whose 95 % interval contains the truth (goal 90–98 %).
Runs on a multiprocessing pool of at most 2 workers; the wall time is reported.

Run: ``python benchmarks/bench_fit_coverage.py [--n 100] [--boot 200] [--workers 2]``;
each finished fit is appended to ``fit_coverage_runs.jsonl`` at once, and
``--summarise FILE`` summarises the runs recorded so far; writes
``benchmarks/results/fit_coverage.{json,md}`` (``--out DIR`` elsewhere).
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from segcore.fit import fit  # noqa: E402
from segcore.fit.synthetic import add_noise, fv_data  # noqa: E402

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


def _init(clean: dict) -> None:
    _CLEAN.update(clean)


def _one(task: tuple[str, int, int]) -> dict:
    problem, i, n_boot = task
    truth, _ = TRUTH[problem]
    data = add_noise(_CLEAN[problem], SIGMA, np.random.default_rng(1000 + i))
    res = fit(problem, data, PROFILE, "cubic", n_boot=n_boot, seed=i)
    out = {"problem": problem, "i": i, "residual_rms": res.residual_rms, "interval": "normal"}
    for k, v in truth.items():
        lo, hi = res.ci95[k]  # type: ignore[misc]
        out[k] = {"value": res.params[k], "ci95": [lo, hi], "covered": bool(lo <= v <= hi)}
    return out


def summarise(rows: list[dict], problems: list[str]) -> dict:
    summary = {}
    for problem in problems:
        truth = TRUTH[problem][0]
        rs = [r for r in rows if r["problem"] == problem]
        per = {}
        for k, v in truth.items():
            cov = [r[k]["covered"] for r in rs]
            vals = np.array([r[k]["value"] for r in rs])
            widths = np.array([r[k]["ci95"][1] - r[k]["ci95"][0] for r in rs])
            # interval sd in the fit's internal coordinate (log10 S_r) against the spread of
            # the estimates: the ratio is 1 for intervals of the right width
            f = np.log10 if k == "Sr" else (lambda a: a)
            ci_sd = np.array([f(r[k]["ci95"][1]) - f(r[k]["ci95"][0]) for r in rs]) / 3.92
            # Runs recorded without an "interval" field had bias-corrected intervals
            # (û − b) ± 1.96 sd; the normal interval û ± 1.96 sd of the same sd (what the fit
            # returns now) is rebuilt from them exactly (no bound was reached).
            mid = np.array([f(r[k]["value"]) for r in rs])
            normal = np.abs(mid - f(np.array(v))) <= 1.96 * ci_sd
            rec = np.array([r.get("interval") != "normal" for r in rs])
            bc = np.array(cov, dtype=bool)[rec]
            cov = np.where(rec, normal, np.array(cov, dtype=bool))
            p = float(np.mean(cov))
            per[k] = {
                "truth": v, "coverage": p, "mc_se": math.sqrt(p * (1 - p) / len(cov)),
                "mean": float(vals.mean()), "sd": float(vals.std(ddof=1)),
                "median_width": float(np.median(widths)),
                "sd_ratio": float(np.mean(ci_sd) / f(vals).std(ddof=1)),
                "coverage_bias_corrected": float(np.mean(bc)) if bc.size else float("nan"),
            }  # fmt: skip
        summary[problem] = {"n": len(rs), "params": per}
    return summary


def write(summary: dict, meta: dict, rows: list[dict], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "fit_coverage.json").write_text(
        json.dumps({"meta": meta, "summary": summary, "runs": rows}, indent=1) + "\n"
    )
    lines = [
        "# Coverage of the 95 % intervals of `segcore fit`",
        "",
        f"Data sets fitted per problem: {meta['n_done']} (of {meta['n_planned']} planned), "
        f"σ = {SIGMA}, {meta['n_boot']} bootstrap refits, {meta['workers']} workers, "
        f"wall time {meta['wall_s']:.0f} s.",
        "",
        "| problem | parameter | truth | coverage | MC s.e. | mean estimate | sd | median CI width "
        "| interval sd / sd of estimates | coverage with bias correction (rejected) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for problem, s in summary.items():
        for k, d in s["params"].items():
            lines.append(
                f"| {problem} | {k} | {d['truth']:g} | {100 * d['coverage']:.0f} % | "
                f"{100 * d['mc_se']:.1f} % | {d['mean']:.4f} | {d['sd']:.4f} | "
                f"{d['median_width']:.4f} | {d.get('sd_ratio', float('nan')):.2f} | "
                f"{100 * d.get('coverage_bias_corrected', float('nan')):.0f} % |"
            )
    (out / "fit_coverage.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100, help="data sets per problem")
    ap.add_argument("--boot", type=int, default=200, help="bootstrap refits per fit")
    ap.add_argument("--workers", type=int, default=2, choices=(1, 2))
    ap.add_argument("--problems", default="homogeneous,graded")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    ap.add_argument("--summarise", type=Path, default=None,
                    help="only summarise the runs recorded so far in this JSON-lines file")  # fmt: skip
    a = ap.parse_args(argv)
    problems = [p for p in a.problems.split(",") if p]
    log = a.out / "fit_coverage_runs.jsonl" if a.summarise is None else a.summarise
    if a.summarise is None:
        t0 = time.perf_counter()
        clean = {p: fv_data(p, TRUTH[p][0], "cubic", TRUTH[p][1], Z, PROFILE, N_CELLS)
                 for p in problems}  # fmt: skip
        tasks = [(p, i, a.boot) for i in range(a.n) for p in problems]  # interleaved
        a.out.mkdir(parents=True, exist_ok=True)
        with (
            mp.get_context("fork").Pool(a.workers, initializer=_init, initargs=(clean,)) as pool,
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
    }  # fmt: skip
    write(summarise(rows, problems), meta, rows, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
