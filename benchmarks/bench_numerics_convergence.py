"""Convergence study of the ξ-march against the exact inflow solutions (part 2 §5–6).

Runs the six inflow structures at N = 100 … 6400 for the chosen schemes and writes a tidy
CSV (structure, scheme, n, l1_error, runtime_s, steps, mass_drift, min_phi, max_phi) plus the
observed L1 orders between successive resolutions.

    python benchmarks/bench_numerics_convergence.py [--nmax 6400] [--out FILE.csv]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys

from segcore.numerics.problems import run_problem

#: (problem, structure, parameters): one case per structure of figs 8 and 11 of part 2
CASES = [
    ("homogeneous", "three-shock", dict(gamma=0.35, phi0=0.5, Sr=1.0, xi=0.6)),
    ("homogeneous", "semi-shock-fan", dict(gamma=0.9, phi0=0.4, Sr=1.0, xi=1.5)),
    ("homogeneous", "fan", dict(gamma=0.9, phi0=0.8, Sr=0.5, xi=4.0)),
    ("graded", "convex", dict(gamma=0.35, psiA=0.5, Sr=1.0, xi=1.0)),
    ("graded", "nonconvex-shock", dict(gamma=0.65, psiA=0.5, Sr=1.0, xi=1.2)),
    ("graded", "nonconvex-semi-shock", dict(gamma=0.9, psiA=0.5, Sr=1.0, xi=2.0)),
]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nmax", type=int, default=6400)
    ap.add_argument("--schemes", default="godunov,muscl-vanleer,muscl-mc")
    ap.add_argument("--out", default="benchmarks/results/convergence.csv")
    args = ap.parse_args(argv)
    rows = []
    for problem, structure, params in CASES:
        for scheme in args.schemes.split(","):
            prev = None
            n = 100
            while n <= args.nmax:
                r = run_problem(problem, n=n, scheme=scheme, **params)
                assert r["structure"] == structure, (r["structure"], structure)
                order = None if prev is None else math.log2(prev / r["l1_error"])
                rows.append(
                    {"problem": problem, "structure": structure, "scheme": scheme, "n": n,
                     "l1_error": r["l1_error"], "order": order, "runtime_s": r["runtime_s"],
                     "steps": r["steps"], "mass_drift": r["mass_drift"],
                     "min_phi": r["min_phi"], "max_phi": r["max_phi"]}
                )  # fmt: skip
                print(structure, scheme, n, f"{r['l1_error']:.3e}", order, f"{r['runtime_s']:.2f}s",
                      file=sys.stderr, flush=True)  # fmt: skip
                prev = r["l1_error"]
                n *= 2
    import os

    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
