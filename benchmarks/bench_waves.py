"""Benchmarks of the breaking-wave core (Gajjar et al. 2016, part 4): field raster, one
particle path, a recirculation-time curve (fig. 16), and the explorer scene's update while γ
is dragged (linear and Bagnold profiles).  Prints a table of medians.

The scene is built headless; γ is set to ``--steps`` fresh values (every update computes a
new wave).  "drag" forces the scene's drag path (half-resolution field, fig. 16 curve left
for the release), as a server session does for updates less than 0.3 s apart; "release" is
the full update (full-resolution field and the curve).  Both over γ ∈ [0.3, 0.99] (all three
structures) and over the lens-tail range γ ∈ [0.75, 0.99] alone.  Wall-clock medians, with
this thread's CPU time (``thread_time``) in brackets (the machine is shared).

    /work/venv/bin/python benchmarks/bench_waves.py [--repeat 15] [--steps 40]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from segcore.waves.breaking import breaking_wave  # noqa: E402
from segcore.waves.paths import particle_path, recirculation_times  # noqa: E402


def median_ms(fn, repeat: int) -> tuple[float, float]:
    """Median wall-clock and CPU (this thread) milliseconds of ``fn()``."""
    fn()  # warm up (caches, imports)
    ts, cs = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.thread_time()
        fn()
        ts.append(time.perf_counter() - t0)
        cs.append(time.thread_time() - c0)
    return 1e3 * statistics.median(ts), 1e3 * statistics.median(cs)


def scene_update_ms(profile: str, drag: bool, g0: float, g1: float, steps: int):
    """Median wall-clock and CPU ms of one scene update while γ moves over [g0, g1]."""
    from app.controls import Controls
    from app.scenes.breaking import BreakingScene

    s = BreakingScene(Controls())
    s.controls.param.update(family="cubic", gamma=0.9, alpha=0.5, Sr=1.0, profile=profile)
    s.activate()
    s.force_drag = drag
    wall, cpu = [], []
    orig = s.update

    def timed(changed):
        t0, c0 = time.perf_counter(), time.thread_time()
        orig(changed)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)

    s.update = timed  # type: ignore[method-assign]
    rng = np.random.default_rng(1)
    for g in np.linspace(g0, g1, steps) + 1e-5 * rng.random(steps):
        s.controls.gamma = float(g)
    if s.alert.visible:
        raise RuntimeError(s.alert.object)
    return 1e3 * statistics.median(wall), 1e3 * statistics.median(cpu)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--steps", type=int, default=40)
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
    for prof in ("linear", "bagnold"):
        for drag in (True, False):
            for g0, g1 in ((0.3, 0.99), (0.75, 0.99)):
                rows.append(
                    (
                        f"scene update, {prof}, {'drag' if drag else 'release'}, gamma {g0}-{g1}",
                        scene_update_ms(prof, drag, g0, g1, args.steps),
                        40.0 if drag else None,
                    )
                )
    w = max(len(n) for n, _, _ in rows)
    print(f"{'measure'.ljust(w)} | median ms | cpu ms | goal ms")
    print(f"{'-' * w}-|-----------|--------|--------")
    for name, (ms, cpu), goal in rows:
        g = "" if goal is None else f"{goal:g}"
        print(f"{name.ljust(w)} | {ms:9.2f} | {cpu:6.2f} | {g}")


if __name__ == "__main__":
    main()
