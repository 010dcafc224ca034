"""Server-side benchmarks of the explorer (not timed tests).

1. One slider update per scene: a scene is built headless, activated, and one control is set
   to a sequence of fresh values (cache misses: every update computes); the time of the whole
   callback (solve, lines, rasters, contours, pushing data into the sources) is recorded.
   Wall-clock (``perf_counter``) and this thread's CPU time (``thread_time``) are both
   reported: the machine is shared, and CPU time is the cost without the other processes'
   interference.  The drag fast path only acts inside a server, so this is the full path.
2. The raster φ(x, z) on 400×200 points per structure (homogeneous and graded, Bagnold
   profile), against a memory-bound floor (one pass over a 400×200 array).

Usage::

    python benchmarks/bench_app.py [--repeats 25] [--json results.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from app.controls import Controls  # noqa: E402
from app.scenes import scene_spec  # noqa: E402

#: (scene, control, values swept) — each value is new, so every update is a cache miss.
SWEEPS: list[tuple[str, str, tuple[float, float]]] = [
    ("flux", "gamma", (0.3, 0.99)),
    ("flux", "Sr", (0.2, 1.5)),
    ("homogeneous", "phi0", (0.05, 0.95)),
    ("homogeneous", "gamma", (0.3, 0.99)),
    ("homogeneous", "Sr", (0.2, 1.5)),
    ("graded", "psiA", (0.1, 0.9)),
    ("graded", "gamma", (0.3, 0.99)),
    ("graded", "Sr", (0.2, 1.5)),
]


def _stats(xs: list[float]) -> dict[str, float]:
    a = np.asarray(xs)
    return {
        "median": float(np.median(a)),
        "p90": float(np.percentile(a, 90)),
        "min": float(a.min()),
    }


def bench_updates(repeats: int) -> list[dict[str, Any]]:
    """Median time of one slider update for each (scene, control)."""
    rows = []
    for slug, name, (lo, hi) in SWEEPS:
        c = Controls()
        scene = scene_spec(slug).load()(c)
        scene.activate()
        # offset the values by an irrational step so that no value repeats a cached one
        vals = lo + (hi - lo) * ((np.arange(repeats) * 0.6180339887498949 + 0.123) % 1.0)
        wall, cpu = [], []
        for v in vals:
            t0, c0 = time.perf_counter(), time.thread_time()
            setattr(c, name, round(float(v), 4))
            cpu.append((time.thread_time() - c0) * 1e3)
            wall.append((time.perf_counter() - t0) * 1e3)
        assert not scene.alert.visible, scene.alert.object
        # a cache hit: back to a value already computed
        hits = []
        for v in vals[:5]:
            t0 = time.perf_counter()
            setattr(c, name, round(float(v), 4))
            hits.append((time.perf_counter() - t0) * 1e3)
        rows.append(
            {
                "scene": slug,
                "control": name,
                "wall_ms": _stats(wall),
                "cpu_ms": _stats(cpu),
                "cache_hit_ms": statistics.median(hits),
            }
        )
    return rows


def bench_rasters(repeats: int) -> list[dict[str, Any]]:
    """φ(x, z) on 400×200 for every inflow structure (Bagnold profile)."""
    from segcore.inflow.graded import graded
    from segcore.inflow.homogeneous import homogeneous
    from segcore.profiles import BagnoldProfile

    prof = BagnoldProfile()
    cases = [
        ("homogeneous", "three-shock", lambda: homogeneous(0.08, 0.5, gamma=0.9)),
        ("homogeneous", "semi-shock-fan", lambda: homogeneous(0.5, 0.5, gamma=0.9)),
        ("homogeneous", "fan", lambda: homogeneous(0.8, 0.5, gamma=0.9)),
        ("graded", "convex", lambda: graded(0.5, 0.5, gamma=0.35)),
        ("graded", "nonconvex-shock", lambda: graded(0.5, 0.5, gamma=0.65)),
        ("graded", "nonconvex-semi-shock", lambda: graded(0.5, 0.5, gamma=0.9)),
    ]
    rows = []
    x = np.linspace(0, 1, 400)
    z = np.linspace(0, 1, 200)
    floor = []
    a = np.random.default_rng(0).random((200, 400))
    for _ in range(repeats):
        t0 = time.perf_counter()
        np.clip(a, 0.0, 1.0)
        floor.append((time.perf_counter() - t0) * 1e3)
    for problem, expect, make in cases:
        sol = make()
        assert sol.structure == expect, (problem, sol.structure)
        sol.raster(400, 200, prof)  # warm-up
        ts, tc, txi = [], [], []
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.thread_time()
            sol.raster(400, 200, prof)
            tc.append((time.thread_time() - c0) * 1e3)
            ts.append((time.perf_counter() - t0) * 1e3)
            t0 = time.perf_counter()
            sol.phi(x[None, :] * sol.domain[1], z[:, None])
            txi.append((time.perf_counter() - t0) * 1e3)
        rows.append(
            {
                "problem": problem,
                "structure": sol.structure,
                "xz_wall_ms": _stats(ts),
                "xz_cpu_ms": _stats(tc),
                "xi_psi_wall_ms": _stats(txi),
            }
        )
    rows.append(
        {
            "problem": "floor",
            "structure": "np.clip of 400×200",
            "xz_wall_ms": _stats(floor),
            "xz_cpu_ms": _stats(floor),
            "xi_psi_wall_ms": _stats(floor),
        }
    )
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=25)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    upd = bench_updates(args.repeats)
    ras = bench_rasters(args.repeats)
    print("\n### Server-side time of one slider update (goal ≤ 30 ms median)\n")
    print(
        "| scene | control | median wall (ms) | p90 wall (ms) | median CPU (ms) | cache hit (ms) |"
    )
    print("|---|---|---|---|---|---|")
    for r in upd:
        print(
            f"| {r['scene']} | {r['control']} | {r['wall_ms']['median']:.1f} | {r['wall_ms']['p90']:.1f} | "
            f"{r['cpu_ms']['median']:.1f} | {r['cache_hit_ms']:.2f} |"
        )
    print("\n### φ(x, z) on a 400×200 raster, Bagnold profile (goal ≤ 5 ms)\n")
    print(
        "| problem | structure | median wall (ms) | median CPU (ms) | (ξ, ψ) raster, median (ms) |"
    )
    print("|---|---|---|---|---|")
    for r in ras:
        print(
            f"| {r['problem']} | {r['structure']} | {r['xz_wall_ms']['median']:.2f} | "
            f"{r['xz_cpu_ms']['median']:.2f} | {r['xi_psi_wall_ms']['median']:.2f} |"
        )
    if args.json:
        args.json.write_text(json.dumps({"updates": upd, "rasters": ras}, indent=1))


if __name__ == "__main__":
    main()
