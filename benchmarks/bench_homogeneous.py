"""Benchmarks of the homogeneous-inflow solution (part 2 §5 of Gajjar's thesis).

1. Time to evaluate φ(x, z) on a 400×200 raster (goal ≤ 5 ms), per structure, for the cubic
   (closed forms) and the quartic (general-flux path: Newton fan inverse, integrated (5.11)),
   with the Bagnold profile (ψ(z) included) and in (ξ, ψ).  Median of repeated runs.
2. Time to build a Solution and its fig. 7 characteristics.
3. L1 error of the first-order Godunov march against the exact cell averages at
   N = 200 … 3200, and the observed order (least-squares slope).

Run: ``python benchmarks/bench_homogeneous.py [--quick]``; prints tables and one JSON line.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

import numpy as np  # noqa: E402

from segcore.flux import CubicFlux, QuarticFlux  # noqa: E402
from segcore.inflow.homogeneous import homogeneous  # noqa: E402
from segcore.numerics.godunov import march_xi_first_order  # noqa: E402
from segcore.profiles import BagnoldProfile  # noqa: E402

SR = 0.5
CASES = [
    ("cubic γ=0.9", CubicFlux(0.9), 0.08),
    ("cubic γ=0.9", CubicFlux(0.9), 0.5),
    ("cubic γ=0.9", CubicFlux(0.9), 0.85),
    ("quartic γ=0.9", QuarticFlux(0.9), 0.005),
    ("quartic γ=0.9", QuarticFlux(0.9), 0.3),
    ("quartic γ=0.9", QuarticFlux(0.9), 0.6),
]
FV_CASES = [
    (CubicFlux(0.9), 0.08, 0.6),
    (CubicFlux(0.35), 0.4, 1.0),
    (CubicFlux(0.9), 0.5, 1.0),
    (CubicFlux(0.9), 0.5, 3.5),
    (CubicFlux(0.9), 0.85, 1.0),
    (CubicFlux(0.9), 0.85, 5.0),
    (QuarticFlux(0.9), 0.3, 2.0),
    (QuarticFlux(0.9), 0.6, 2.0),
]


def timings_ms(fn, repeat: int) -> list[float]:
    fn()
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append((time.perf_counter() - t0) * 1e3)
    return ts


def median_ms(fn, repeat: int) -> float:
    return statistics.median(timings_ms(fn, repeat))


def bench_raster(repeat: int) -> list[dict[str, object]]:
    prof = BagnoldProfile()
    rows = []
    for label, fl, p0 in CASES:
        sol = homogeneous(p0, SR, flux=fl)
        rows.append(
            {
                "flux": label,
                "phi0": p0,
                "structure": sol.structure,
                "raster_xz_ms": median_ms(lambda s=sol: s.raster(400, 200, prof), repeat),
                "raster_xz_min_ms": min(timings_ms(lambda s=sol: s.raster(400, 200, prof), repeat)),
                "raster_xipsi_ms": median_ms(lambda s=sol: s.raster(400, 200), repeat),
                "build_ms": median_ms(lambda f=fl, p=p0: homogeneous(p, SR, flux=f), repeat),
                "characteristics_ms": median_ms(lambda s=sol: s.characteristics(24), repeat),
            }
        )
    return rows


def bench_fv(ns: list[int]) -> list[dict[str, object]]:
    import homogeneous_reference as ref

    rows = []
    for fl, p0, xi in FV_CASES:
        sol = homogeneous(p0, SR, flux=fl)
        errs = []
        for n in ns:
            num, _ = march_xi_first_order(fl, SR, np.full(n, p0), xi)
            ex = ref.exact_cell_averages(sol, fl, p0, SR, xi, n)
            errs.append(float(np.mean(np.abs(num - ex))))
        rate = float(-np.polyfit(np.log(ns), np.log(errs), 1)[0])
        rows.append(
            {
                "flux": repr(fl),
                "phi0": p0,
                "xi": xi,
                "structure": sol.structure,
                "l1": errs,
                "order": rate,
            }
        )
    return rows


def main() -> None:
    quick = "--quick" in sys.argv
    raster = bench_raster(5 if quick else 30)
    print(
        f"{'flux':<14} {'phi0':>6} {'structure':<15} {'φ(x,z) ms':>9} {'min':>6} {'φ(ξ,ψ) ms':>9} "
        f"{'build ms':>8} {'chars ms':>8}"
    )
    for r in raster:
        print(
            f"{r['flux']:<14} {r['phi0']:>6} {r['structure']:<15} {r['raster_xz_ms']:>9.2f} "
            f"{r['raster_xz_min_ms']:>6.2f} {r['raster_xipsi_ms']:>9.2f} {r['build_ms']:>8.2f} {r['characteristics_ms']:>8.2f}"
        )
    ns = [200, 400, 800] if quick else [200, 400, 800, 1600, 3200]
    fv = bench_fv(ns)
    print("\nL1 error of the first-order Godunov march, N = " + ", ".join(map(str, ns)))
    for r in fv:
        errs = " ".join(f"{e:.2e}" for e in r["l1"])
        print(
            f"{r['flux']:<22} φ₀={r['phi0']:<5} ξ={r['xi']:<4} {r['structure']:<15} {errs}"
            f"  order {r['order']:.2f}"
        )
    print(json.dumps({"raster": raster, "fv": fv}))


if __name__ == "__main__":
    main()
