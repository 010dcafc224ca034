"""Benchmarks of the breaking-wave core (Gajjar et al. 2016, part 4): field raster, one
particle path, and a recirculation-time curve (fig. 16).  Prints a table of medians.

    /work/venv/bin/python benchmarks/bench_waves.py [--repeat 15]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from segcore.waves.breaking import breaking_wave
from segcore.waves.paths import particle_path, recirculation_times


def median_ms(fn, repeat: int) -> float:
    fn()  # warm up (caches, imports)
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(ts)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    r = args.repeat
    rows = []
    for g in (0.35, 0.65, 0.9):
        sol = breaking_wave(g, 0.5, 0.9, 0.1, 1.0)
        rows.append(
            (
                f"field raster 400x200 ({sol.structure})",
                median_ms(lambda s=sol: s.raster(400, 200), r),
                10.0,
            )
        )
    sol = breaking_wave(0.9, 0.5, 0.9, 0.1, 1.0)
    rows.append(
        ("build lens-tail wave (gamma = 0.9)", median_ms(lambda: breaking_wave(0.9, 0.5), r), None)
    )
    rows.append(
        (
            "one particle path, large, lens-tail",
            median_ms(lambda: particle_path(sol, "large", 0.102, 0.1888), r),
            2.0,
        )
    )
    rows.append(
        (
            "one particle path, small, lens-tail",
            median_ms(lambda: particle_path(sol, "small", 0.6, -0.44), r),
            2.0,
        )
    )
    z = np.linspace(0.1005, 0.4995, 200)
    rows.append(
        (
            "recirculation-time curve, 200 heights",
            median_ms(lambda: recirculation_times(sol, "large", z, 0.1888, n=60), max(r // 3, 3)),
            200.0,
        )
    )
    w = max(len(n) for n, _, _ in rows)
    print(f"{'measure'.ljust(w)} | median ms | goal ms")
    print(f"{'-' * w}-|-----------|--------")
    for name, ms, goal in rows:
        print(f"{name.ljust(w)} | {ms:9.2f} | {'' if goal is None else f'{goal:g}'}")


if __name__ == "__main__":
    main()
