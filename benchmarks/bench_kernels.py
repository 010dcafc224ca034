"""Compiled-kernel goals as same-run ratios (segcore finite volumes, parts 2 and 4 of Gajjar 2016).

Measured in one run on one machine (medians of ``--repeat`` runs, wall-clock and process
CPU time; the load average is recorded because the machine may be shared, and on a loaded
machine the CPU-time ratios are the meaningful ones):

1. first-order Godunov, homogeneous inflow γ = 0.9, φ₀ = 0.5, S_r = 0.5, ξ = 2, N = 3200,
   CFL 0.9 (part 2 §5): segcore's march against a plain C loop of the same scheme (the
   same exact Godunov flux, forward Euler, CFL step and Kahan-compensated update), written
   below and compiled on the fly with the system ``cc -O2`` into a temporary directory.
   Goal: ≤ 1.5× the C loop; the two final profiles must agree to 1e-12;
2. the 2D MUSCL solver (breaking-wave formation, part 4 (1.1), 96 × 48 cells, t = 60): cost
   per cell-step ≤ 8× the 1D C loop's;
3. the explorer's breaking-wave formation job (``run_problem`` as the scene calls it, 60
   snapshots, 96 × 48 cells, t = 60): wall time ≤ 3 s;
4. the numba compile time of the first call (a fresh cache directory) and the cache load.

    python benchmarks/bench_kernels.py [--repeat 5] [--out benchmarks/results]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from segcore.flux import CubicFlux
from segcore.numerics.march import march_xi
from segcore.numerics.problems import run_problem
from segcore.numerics.warm import warm

C_SOURCE = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
/* first-order Godunov for phi_xi + (-k p(1-p)(1-g p))_psi = 0, zero wall fluxes */
static double srF(double p, double k, double g) {
    double t = (1.0 - p) * p;
    if (g != 0.0) t *= 1.0 + p * (-g);
    return t * k;
}
int main(int argc, char **argv) {
    int n = atoi(argv[1]), reps = atoi(argv[2]);
    double k = atof(argv[3]), g = atof(argv[4]), c = atof(argv[5]), smax = atof(argv[6]);
    double phi0 = atof(argv[7]), xi_end = atof(argv[8]), nu = atof(argv[9]);
    double *phi = malloc(n * sizeof(double)), *comp = malloc(n * sizeof(double));
    double *d = malloc(n * sizeof(double));
    double dz = 1.0 / n, inv_dz = 1.0 / dz;
    long steps = 0;
    for (int r = 0; r < reps; r++) {
        for (int i = 0; i < n; i++) { phi[i] = phi0; comp[i] = 0.0; }
        struct timespec t0, t1;
        clock_t c0 = clock();
        clock_gettime(CLOCK_MONOTONIC, &t0);
        double xi = 0.0;
        steps = 0;
        while (xi < xi_end * (1.0 - 1e-15)) {
            double dt = nu * dz / smax;
            if (dt > xi_end - xi) dt = xi_end - xi;
            double gm = 0.0;
            for (int i = 0; i < n - 1; i++) {
                double a = srF(phi[i] > c ? phi[i] : c, k, g);
                double b = srF(phi[i + 1] < c ? phi[i + 1] : c, k, g);
                double G = -(a < b ? a : b);
                d[i] = (gm - G) * inv_dz * dt;
                gm = G;
            }
            d[n - 1] = gm * inv_dz * dt;
            for (int i = 0; i < n; i++) {  /* Kahan-compensated update */
                double y = d[i] - comp[i], t = phi[i] + y;
                comp[i] = (t - phi[i]) - y;
                phi[i] = t;
            }
            xi += dt;
            steps++;
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        printf("%.9f %.9f\n", (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec),
               (double)(clock() - c0) / CLOCKS_PER_SEC);
    }
    printf("steps %ld\n", steps);
    for (int i = 0; i < n; i++) printf("%.17g\n", phi[i]);
    return 0;
}
"""

GAMMA, PHI0, SR, XI, N, CFL = 0.9, 0.5, 0.5, 2.0, 3200, 0.9


def c_loop(tmp: str, repeat: int) -> tuple[float, float, int, np.ndarray]:
    """Compile and run the C reference: (median wall, median CPU time, steps, profile)."""
    src, exe = os.path.join(tmp, "godunov.c"), os.path.join(tmp, "godunov")
    with open(src, "w") as fh:
        fh.write(C_SOURCE)
    subprocess.run(["cc", "-O2", "-o", exe, src], check=True)
    fl = CubicFlux(GAMMA)
    args = [N, repeat, SR * fl.A, GAMMA, fl.critical_points[0], SR * fl.max_abs_dF, PHI0, XI, CFL]
    out = subprocess.run([exe] + [repr(float(a)) if isinstance(a, float) else str(a)
                                  for a in args], check=True, capture_output=True, text=True)  # fmt: skip
    lines = out.stdout.split("\n")
    wall = [float(v.split()[0]) for v in lines[:repeat]]
    cpu = [float(v.split()[1]) for v in lines[:repeat]]
    steps = int(lines[repeat].split()[1])
    phi = np.array([float(v) for v in lines[repeat + 1 : repeat + 1 + N]])
    return statistics.median(wall), statistics.median(cpu), steps, phi


def _cpu(fn):
    c0 = time.process_time()
    out = fn()
    return out, time.process_time() - c0


def segcore_godunov(repeat: int) -> tuple[float, float, int, np.ndarray]:
    """segcore's first-order march: median step-loop wall time it reports, median CPU time."""
    runs = [_cpu(lambda: march_xi(CubicFlux(GAMMA), SR, np.full(N, PHI0), XI, "godunov", CFL))
            for _ in range(repeat)]  # fmt: skip
    r = runs[-1][0]
    return (statistics.median(x[0].runtime_s for x in runs),
            statistics.median(x[1] for x in runs), r.steps, r.phi)  # fmt: skip


def wave(repeat: int, snapshots: int = 0) -> tuple[float, float, int, dict]:
    """The breaking-wave job at 96 × 48 cells, t = 60: (median call wall time, median call
    CPU time, steps, last result)."""
    walls, cpus, out = [], [], {}
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = run_problem("breaking-wave", n=48, gamma=0.0, alpha=0.5, Sr=1.0, t=60.0,
                          snapshots=snapshots)  # fmt: skip
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus), out["steps"], out


def compile_times() -> dict[str, float]:
    """Wall time of ``python -m segcore.numerics.warm`` with a fresh cache, then cached."""
    res = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for key in ("compile_s", "cache_load_s"):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "segcore.numerics.warm"], check=True, env=env,
                           capture_output=True)  # fmt: skip
            res[key] = time.perf_counter() - t0
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import segcore.numerics"], check=True, env=env)
        res["import_s"] = time.perf_counter() - t0
    return res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--no-compile", action="store_true", help="skip the compile-time runs")
    args = ap.parse_args(argv)
    load0 = os.getloadavg()
    warm()
    with tempfile.TemporaryDirectory() as tmp:
        t_c, cpu_c, steps_c, phi_c = c_loop(tmp, args.repeat)
    t_s, cpu_s, steps_s, phi_s = segcore_godunov(args.repeat)
    m = max(1, args.repeat // 2)
    wall_w, cpu_w, steps_w, _ = wave(m)
    wall_scene, cpu_scene, _, scene = wave(m, snapshots=60)
    cells = steps_w * 96 * 48
    res = {
        "load_avg_before": load0,
        "backend": scene["backend"],
        "godunov_1d": {"c_wall_s": t_c, "segcore_wall_s": t_s, "wall_ratio": t_s / t_c,
                       "c_cpu_s": cpu_c, "segcore_cpu_s": cpu_s, "cpu_ratio": cpu_s / cpu_c,
                       "goal": 1.5, "steps": [steps_c, steps_s],
                       "max_abs_diff": float(np.max(np.abs(phi_c - phi_s)))},
        "muscl_2d": {"steps": steps_w, "cpu_ns_per_cell_step": 1e9 * cpu_w / cells,
                     "c_1d_cpu_ns_per_cell_step": 1e9 * cpu_c / (steps_c * N),
                     "cpu_ratio": (cpu_w / cells) / (cpu_c / (steps_c * N)),
                     "wall_ratio": (wall_w / cells) / (t_c / (steps_c * N)), "goal": 8.0},
        "scene_wave_96x48_t60": {"wall_s": wall_scene, "cpu_s": cpu_scene, "goal": 3.0,
                                 "snapshots": len(scene["history"]["t"])},
    }  # fmt: skip
    if not args.no_compile:
        res["numba"] = compile_times()
    res["load_avg_after"] = os.getloadavg()
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "bench_kernels.json"), "w") as fh:
        json.dump(res, fh, indent=1)
    print(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
