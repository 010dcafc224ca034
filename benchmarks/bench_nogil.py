"""A relaxation on a worker thread, and the event loop meanwhile (part 4 (1.1) with remixing).

The explorer's breaking-wave scene relaxes the diffusive wave of the next slider step on a
worker thread while the session's event loop goes on serving the page
(``app/scenes/breaking_diffusion.py``, ``prefetch_relaxed``).  This measures what that costs
the loop: a fixed pure-Python workload (a stand-in for the loop's own work) timed alone and
while :func:`segcore.numerics.diffusive_wave` runs on another thread, at the scene's release
grid (64 × 32 cells, the shared controls' defaults), with

- the library's compiled kernels, whose entry points release the GIL (``nogil=True``), and
- the same kernel compiled here without ``nogil`` (it holds the GIL for each call),

in the same run, medians of ``--repeat`` rounds.  Goal: the workload takes at most 1.3 times
as long with a relaxation on a worker (the compiled kernels) as alone.

    python benchmarks/bench_nogil.py [--repeat 9] [--json benchmarks/results/bench_nogil.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import threading
import time
from pathlib import Path

from segcore.flux import CubicFlux
from segcore.numerics import kernels as K
from segcore.numerics.wave_diffusion import diffusive_wave
from segcore.profiles import BagnoldProfile
from segcore.waves.breaking import breaking_wave

#: Iterations of the pure-Python workload (about 15–20 ms on the reference machine).
WORK = 300_000


def python_work(n: int = WORK) -> float:
    """Seconds of a fixed pure-Python loop (it needs the GIL throughout)."""
    t = time.perf_counter()
    s = 0
    for i in range(n):
        s += i * i
    return time.perf_counter() - t


def with_worker(sol, Dr: float) -> tuple[float, float]:
    """(workload seconds, relaxation seconds) with the relaxation on another thread."""
    out: dict[str, float] = {}

    def relax() -> None:
        t = time.perf_counter()
        diffusive_wave(sol, Dr, 64, 32)
        out["relax"] = time.perf_counter() - t

    th = threading.Thread(target=relax)
    th.start()
    time.sleep(0.01)  # the worker is inside its kernel calls
    work = python_work()
    th.join()
    return work, out["relax"]


def measure(sol, repeat: int) -> dict[str, float]:
    alone = [python_work() for _ in range(repeat)]
    both = [with_worker(sol, 0.004 + 1e-5 * k) for k in range(repeat)]
    work = statistics.median(w for w, _ in both)
    return {
        "work_alone_ms": 1e3 * statistics.median(alone),
        "work_with_relaxation_ms": 1e3 * work,
        "relaxation_ms": 1e3 * statistics.median(r for _, r in both),
        "ratio": work / statistics.median(alone),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    if K.backend() != "numba":
        print("numba is not the kernel backend here: nothing to measure")
        return 0
    import numba

    sol = breaking_wave(flux=CubicFlux(0.9), profile=BagnoldProfile(), Hup=0.9, Hdown=0.1, Sr=0.5)
    diffusive_wave(sol, 0.004, 64, 32)  # compiled (or loaded) before the rounds
    result = {"load": os.getloadavg()[0], "nogil": measure(sol, args.repeat)}
    released = K.plane_advance
    K.plane_advance = numba.njit(K.plane_advance.py_func)  # the same kernel, holding the GIL
    try:
        diffusive_wave(sol, 0.004, 64, 32)
        result["gil_held"] = measure(sol, args.repeat)
    finally:
        K.plane_advance = released
    for name in ("nogil", "gil_held"):
        r = result[name]
        print(f"{name:9s} workload alone {r['work_alone_ms']:.1f} ms, with a relaxation on a "
              f"worker {r['work_with_relaxation_ms']:.1f} ms ({r['ratio']:.2f}×); "
              f"relaxation {r['relaxation_ms']:.0f} ms")  # fmt: skip
    ok = result["nogil"]["ratio"] <= 1.3
    print(f"goal (≤ 1.3× with the compiled kernels): {'met' if ok else 'missed'}")
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
