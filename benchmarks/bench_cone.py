"""Benchmarks of the cone model (part 5 of Gajjar's thesis).

1. Steady-theory update of the explorer's cone scene (goal ≤ 20 ms): median time of a Q slider
   move (the (5.59)–(5.60) profiles, markers, plan view and summary pushed into the sources).
2. The axisymmetric depth-averaged simulation of a full 20 s experiment (goal ≤ 10 s) at the
   coarsest resolution whose front position r_f(20 s) is within 0.5% of the finest run (n = 800),
   i.e. converged to 1% with a factor-two margin for the finest run's own error.

Run: ``python benchmarks/bench_cone.py [--quick]``; prints a table and one JSON line.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

from segcore.cone.simulation import simulate  # noqa: E402


def bench_scene(n_updates: int = 60) -> dict[str, float]:
    from app.controls import Controls
    from app.scenes.cone import ConeScene

    scene = ConeScene(Controls())
    scene.activate()
    times = []
    for q in np.linspace(8.0, 36.0, n_updates):
        t0 = time.perf_counter()
        scene.Q = float(q)
        times.append((time.perf_counter() - t0) * 1e3)
    assert not scene.alert.visible
    return {"scene_update_median_ms": statistics.median(times), "scene_update_max_ms": max(times)}


def bench_sim(Q: float = 20e-6, T: float = 20.0, quick: bool = False) -> dict[str, object]:
    ns = [100, 200, 400] if quick else [100, 200, 400, 800]
    runs = {}
    for n in ns:
        res = simulate(Q, T, n=n, dt_out=0.5)
        runs[n] = (float(res.r_front[-1]), res.r_thin, res.runtime_s, res.steps)
    ref = runs[ns[-1]][0]
    conv = [(n, abs(v[0] - ref) / ref) for n, v in runs.items() if n <= ns[-1] // 4]
    n_ok = next((n for n, e in conv if e < 0.005), ns[-2])
    reps = [simulate(Q, T, n=n_ok, dt_out=0.5).runtime_s for _ in range(3)]
    return {
        "Q_cm3s": Q * 1e6,
        "T_s": T,
        "r_front_mm": {n: round(v[0] * 1e3, 3) for n, v in runs.items()},
        "r_thin_mm": {n: None if v[1] is None else round(v[1] * 1e3, 2) for n, v in runs.items()},
        "runtime_s": {n: round(v[2], 3) for n, v in runs.items()},
        "steps": {n: v[3] for n, v in runs.items()},
        "n_converged_1pct": n_ok,
        "rel_diff_vs_finest": {n: round(e, 5) for n, e in conv},
        "sim_median_s": statistics.median(reps),
    }


def main() -> None:
    quick = "--quick" in sys.argv
    out: dict[str, object] = {}
    out.update(bench_scene())
    out.update(bench_sim(quick=quick))
    print("| measure | goal | measured (median) |")
    print("|---|---|---|")
    print(f"| steady-theory scene update | ≤ 20 ms | {out['scene_update_median_ms']:.2f} ms |")
    print(
        f"| 20 s simulation, n = {out['n_converged_1pct']} (r_f within 1% of n = "
        f"{max(out['r_front_mm'])}) | ≤ 10 s | {out['sim_median_s']:.2f} s |"
    )
    print(json.dumps(out))


if __name__ == "__main__":
    main()
