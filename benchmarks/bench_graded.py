"""Benchmarks of the normally graded inflow (part 2 §6) and the shear box (part 3 §3.2).

1. Time to evaluate φ(x, z) on a 400×200 raster (goal ≤ 5 ms) per structure, cubic (closed
   forms, Ferrari inverse of the non-centred fan) and quartic (general-flux path), with the
   Bagnold profile (ψ(z) included) and in (ξ, ψ); the same 80 000 points passed as flat 1-D
   arrays (no separable raster); build time of the Solution.  Medians.
2. L1 error of the first-order Godunov march against exact cell averages, N = 200 … 1600,
   and the observed order (least-squares slope).
3. Shear box: segregation time (vectorised over 1001 Φ) and one steady profile.

Run: ``python benchmarks/bench_graded.py [--quick]``; prints tables and one JSON line.
"""

from __future__ import annotations

import json
import math
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from segcore.flux import CubicFlux, QuarticFlux  # noqa: E402
from segcore.inflow.graded import graded  # noqa: E402
from segcore.numerics.godunov import cell_averages, march_xi_first_order  # noqa: E402
from segcore.profiles import BagnoldProfile  # noqa: E402
from segcore.shearbox import segregation_time, steady_profile  # noqa: E402

SR = 0.5
CASES = [
    ("cubic γ=0.35", CubicFlux(0.35), 0.5),
    ("cubic γ=0.65", CubicFlux(0.65), 0.5),
    ("cubic γ=0.9", CubicFlux(0.9), 0.5),
    ("cubic γ=1", CubicFlux(1.0), 0.05),
    ("quartic γ=0.7", QuarticFlux(0.7), 0.98),
    ("quartic γ=0.7", QuarticFlux(0.7), 0.4),
]
FV_CASES = [(0.35, 0.5), (0.65, 0.5), (0.9, 0.5), (1.0, 0.05)]


def median_ms(fn, repeat: int) -> float:
    fn()
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(ts)


def bench_raster(repeat: int) -> list[dict]:
    prof = BagnoldProfile()
    rows = []
    for label, fl, pa in CASES:
        sol = graded(pa, SR, flux=fl)
        xg = np.linspace(*sol.domain[:2], 400)
        pg = prof.psi(np.linspace(sol.domain[2], sol.domain[3], 200))
        xf, pf = (a.ravel().copy() for a in np.broadcast_arrays(xg[None, :], pg[:, None]))
        rows.append(
            {
                "flux": label,
                "psiA": pa,
                "structure": sol.structure,
                "variant": sol.params["variant"],
                "raster_xz_ms": median_ms(lambda s=sol: s.raster(400, 200, prof), repeat),
                "raster_xipsi_ms": median_ms(lambda s=sol: s.raster(400, 200), repeat),
                "flat_ms": median_ms(lambda s=sol, a=xf, b=pf: s.phi(a, b), repeat),
                "build_ms": median_ms(
                    lambda f=fl, p=pa: graded(p, SR, flux=f), max(3, repeat // 4)
                ),
            }
        )
    return rows


def bench_fv(ns: list[int]) -> list[dict]:
    rows = []
    for g, pa in FV_CASES:
        sol = graded(pa, 1.0, gamma=g)
        xf = sol.values["xi_F"]
        x = 0.5 * (xf if math.isfinite(xf) else sol.values["xi_C"])
        errs = []
        for n in ns:
            phi0 = cell_averages(lambda p, pa=pa: np.where(p >= pa, 1.0, 0.0), n)
            ph, _ = march_xi_first_order(sol.flux, 1.0, phi0, x)
            ex = cell_averages(lambda p, s=sol, x=x: s.phi(np.full_like(p, x), p), n)
            errs.append(float(np.mean(np.abs(ph - ex))))
        order = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
        rows.append(
            {
                "gamma": g,
                "psiA": pa,
                "structure": sol.structure,
                "xi": x,
                "L1": errs,
                "order": float(order),
            }
        )
    return rows


def bench_shearbox(repeat: int) -> dict:
    P = np.linspace(0, 1, 1001)
    return {
        "t_s_1001_ms": median_ms(lambda: segregation_time(P, 0.03, kappa=0.89), repeat),
        "steady_201_ms": median_ms(
            lambda: steady_profile(0.5, 0.03, 0.03 / 29.6, kappa=0.89, n=201), repeat
        ),
        "steady_quartic_201_ms": median_ms(
            lambda: steady_profile(0.5, 0.03, 0.03 / 29.6, flux=QuarticFlux(0.9), n=201), repeat
        ),
    }


def main() -> None:
    quick = "--quick" in sys.argv
    repeat = 5 if quick else 25
    ns = [200, 400, 800] if quick else [200, 400, 800, 1600]
    rast = bench_raster(repeat)
    print("| flux | ψ_A | structure | φ(x,z) 400×200 ms | φ(ξ,ψ) ms | flat 1-D ms | build ms |")
    print("|---|---|---|---|---|---|---|")
    for r in rast:
        st = r["structure"] + (f" ({r['variant']})" if r["variant"] else "")
        print(
            f"| {r['flux']} | {r['psiA']:g} | {st} | {r['raster_xz_ms']:.2f} | "
            f"{r['raster_xipsi_ms']:.2f} | {r['flat_ms']:.2f} | {r['build_ms']:.2f} |"
        )
    fv = bench_fv(ns)
    print("\n| γ | ψ_A | structure | ξ | " + " | ".join(f"L1 N={n}" for n in ns) + " | order |")
    print("|---|---|---|---|" + "---|" * len(ns) + "---|")
    for r in fv:
        print(
            f"| {r['gamma']:g} | {r['psiA']:g} | {r['structure']} | {r['xi']:.3f} | "
            + " | ".join(f"{e:.2e}" for e in r["L1"])
            + f" | {r['order']:.2f} |"
        )
    sb = bench_shearbox(repeat)
    print(
        f"\nshear box: t_s on 1001 Φ {sb['t_s_1001_ms']:.2f} ms; steady profile (cubic) "
        f"{sb['steady_201_ms']:.1f} ms, (quartic) {sb['steady_quartic_201_ms']:.1f} ms"
    )
    print(json.dumps({"raster": rast, "fv": fv, "shearbox": sb}))


if __name__ == "__main__":
    main()
