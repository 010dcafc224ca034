"""Fitting D_r (``segcore fit --Dr fit``): fit times and coverage of the profile intervals.

Gajjar (2016, thesis), part 2 §5–6 with the remixing of part 3 (3.2).  For each problem
(homogeneous and normally graded inflow, cubic flux, Bagnold profile) one true parameter
set with D_r = 0.02, a diffusive field from a fine march (600 cells, RK3 van Leer: not the
128-cell MUSCL–Hancock march the fit evaluates) at four stations × 20 heights, and ``--n``
data sets made by adding Gaussian noise (σ = 0.02, clipped to [0, 1]).  Each data set is
fitted with D_r free and profile-likelihood intervals; reported per parameter: coverage of
the truth, its Monte-Carlo standard error, mean and sd of the estimates; and the median fit
time and number of marches, with the load average (the machine is shared).

Run: ``python benchmarks/bench_fit_dr.py [--n 20]``; writes
``benchmarks/results/fit_dr.{json,md}`` (``--out DIR`` elsewhere).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from segcore.fit import fit  # noqa: E402
from segcore.fit.data import FitData  # noqa: E402
from segcore.fit.synthetic import add_noise  # noqa: E402
from segcore.flux import make_flux  # noqa: E402
from segcore.numerics import inflow_cells, march_xi  # noqa: E402
from segcore.profiles import parse_profile  # noqa: E402

SIGMA = 0.02
PROFILE = "bagnold"
Z = np.linspace(0.025, 0.975, 20)
#: problem → (true parameters, stations)
TRUTH = {
    "homogeneous": ({"gamma": 0.9, "phi0": 0.6, "Sr": 1.0, "Dr": 0.02}, [0.5, 1.0, 2.0, 3.0]),
    "graded": ({"gamma": 0.8, "psiA": 0.4, "Sr": 1.0, "Dr": 0.02}, [0.4, 0.8, 1.6, 2.4]),
}
N_FINE = 600


def fine_data(problem: str) -> FitData:
    """The diffusive field of a fine RK3 van Leer march at the stations × :data:`Z`."""
    truth, stations = TRUTH[problem]
    psi_c = (np.arange(N_FINE) + 0.5) / N_FINE
    psi = parse_profile(PROFILE).psi(Z)
    flux = make_flux("cubic", gamma=truth["gamma"])
    value = truth["phi0" if problem == "homogeneous" else "psiA"]
    phi, here, rows = inflow_cells(problem, value, N_FINE), 0.0, []
    for xi in stations:
        phi = march_xi(flux, truth["Sr"], phi, xi - here, "muscl-vanleer-rk3", Dr=truth["Dr"]).phi
        here = xi
        rows.append(np.interp(psi, psi_c, phi))
    xs = np.repeat(np.asarray(stations, dtype=float), Z.size)
    return FitData(xs, np.tile(Z, len(stations)), np.clip(np.concatenate(rows), 0, 1), problem)


def run(problem: str, n: int) -> list[dict]:
    truth, _ = TRUTH[problem]
    clean = fine_data(problem)
    rows = []
    for i in range(n):
        data = add_noise(clean, SIGMA, np.random.default_rng(2000 + i))
        t0 = time.process_time()
        res = fit(problem, data, PROFILE, "cubic", Dr="fit", n_boot=1)
        row: dict = {"problem": problem, "i": i, "cpu_s": time.process_time() - t0,
                     "wall_s": res.runtime_s, "n_marches": res.to_dict()["n_marches"],
                     "residual_rms": res.residual_rms}  # fmt: skip
        for k, v in truth.items():
            lo, hi = res.ci95[k]  # type: ignore[misc]
            row[k] = {"value": res.params[k], "ci95": [lo, hi], "covered": bool(lo <= v <= hi)}
        rows.append(row)
        print(f"{problem} {i}: {row['cpu_s']:.2f} s CPU, {row['n_marches']} marches, "
              + ", ".join(f"{k} {'in' if row[k]['covered'] else 'OUT'}" for k in truth),
              flush=True)  # fmt: skip
    return rows


def summarise(rows: list[dict]) -> dict:
    out: dict = {}
    for problem, (truth, _) in TRUTH.items():
        rs = [r for r in rows if r["problem"] == problem]
        if not rs:
            continue
        per = {}
        for k, v in truth.items():
            cov = float(np.mean([r[k]["covered"] for r in rs]))
            vals = np.array([r[k]["value"] for r in rs])
            per[k] = {"truth": v, "coverage": cov, "mc_se": math.sqrt(cov * (1 - cov) / len(rs)),
                      "mean": float(vals.mean()), "sd": float(vals.std(ddof=1)),
                      "median_width": float(np.median([r[k]["ci95"][1] - r[k]["ci95"][0]
                                                       for r in rs]))}  # fmt: skip
        out[problem] = {
            "n": len(rs), "params": per,
            "median_cpu_s": float(np.median([r["cpu_s"] for r in rs])),
            "median_wall_s": float(np.median([r["wall_s"] for r in rs])),
            "median_marches": float(np.median([r["n_marches"] for r in rs])),
        }  # fmt: skip
    return out


def markdown(summary: dict, load: tuple[float, float, float]) -> str:
    lines = [
        f"Fits with D_r free (σ = {SIGMA}, truth D_r = 0.02); load average "
        f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (2 cores, shared).",
        "",
        "| problem | parameter | truth | coverage | MC s.e. | mean | sd | median CI width |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for problem, s in summary.items():
        for k, p in s["params"].items():
            lines.append(f"| {problem} | {k} | {p['truth']:g} | {100 * p['coverage']:.0f} % | "
                         f"{100 * p['mc_se']:.1f} % | {p['mean']:.4f} | {p['sd']:.4f} | "
                         f"{p['median_width']:.4f} |")  # fmt: skip
    lines.append("")
    for problem, s in summary.items():
        lines.append(f"- {problem}: {s['n']} data sets, median {s['median_cpu_s']:.2f} s CPU "
                     f"({s['median_wall_s']:.2f} s wall), {s['median_marches']:.0f} marches")  # fmt: skip
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20, help="data sets per problem")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    args = ap.parse_args()
    rows = [r for problem in TRUTH for r in run(problem, args.n)]
    load = os.getloadavg()
    summary = summarise(rows)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "fit_dr.json").write_text(json.dumps({"summary": summary, "runs": rows,
                                                 "loadavg": load}, indent=1))  # fmt: skip
    text = markdown(summary, load)
    (out / "fit_dr.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
