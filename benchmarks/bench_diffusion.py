"""Server-side cost of the D_r > 0 overlays of the inflow and breaking-wave scenes (not a test).

Part 2 §§5–6 with remixing: each update marches φ_ξ + (−S_r F)_ψ = (D_r φ_ψ)_ψ over the
drawn window (:mod:`app.scenes.inflow_diffusion`).  A scene is built headless in a stand-in
server document, so the drag path is taken as in a browser session (updates less than
0.3 s apart: half-resolution raster, the overlay on its drag cell count); every value is new
(cache misses).  Measured, in the same run:

- ``baseline``: dragging φ₀ (ψ_A) at D_r = 0 — the scene as it is without the overlay;
- ``drag Dr``: dragging the D_r slider over fresh values;
- ``drag phi0 at Dr``: dragging φ₀ (ψ_A) with D_r = 0.002 (the overlay follows the drag;
  values between those of the baseline, so the exact solutions are new as well);
- ``release``: the full-resolution redraw once the drag stops (the refine callback).

The breaking-wave scene (part 4 (1.1) with remixing, :mod:`app.scenes.breaking_diffusion`)
is measured the same way at the shared controls' defaults (γ = 0.9, S_r = 0.5, Bagnold):
``baseline`` drags γ at D_r = 0, ``drag Dr`` drags D_r, ``drag gamma at Dr`` drags γ at
D_r = 0.01 (each a warm-started relaxation on the drag grid), ``release`` is the relaxation
on the release grid from the exact wave (a cache miss).

Wall-clock and this thread's CPU time (the machine is shared); medians.

Usage::

    python benchmarks/bench_diffusion.py [--repeats 25] [--json results.json] [--only breaking]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bokeh.document import Document  # noqa: E402
from panel.io.state import set_curdoc  # noqa: E402

from app.controls import Controls  # noqa: E402
from app.scenes import scene_spec  # noqa: E402

SCENES = (("homogeneous", "phi0"), ("graded", "psiA"))


class _ServerDoc(Document):
    """A document that claims a server session; its timeout callbacks are kept, not run."""

    def __init__(self) -> None:
        super().__init__()
        self.timeouts: list[Any] = []

    @property
    def session_context(self) -> Any:
        return object()

    def add_timeout_callback(self, cb: Any, ms: int) -> Any:
        self.timeouts.append(cb)

    def add_next_tick_callback(self, cb: Any) -> Any:
        self.timeouts.append(cb)


def _fresh(lo: float, hi: float, n: int, step: float) -> list[float]:
    """``n`` distinct values of [lo, hi] on the slider's grid, in a scrambled order."""
    grid = np.arange(round(lo / step), round(hi / step) + 1) * step
    idx = (np.arange(n) * 0.6180339887498949 * grid.size).astype(int) % grid.size
    vals = list(dict.fromkeys(round(float(v), 6) for v in grid[idx]))
    return vals[:n]


def _drag(scene: Any, target: Any, name: str, values: list[float]) -> dict[str, Any]:
    """Median wall/CPU ms of drag updates setting ``target.name`` to each of ``values``."""
    wall, cpu = [], []
    scene.force_drag = True  # every step is a drag step (the slider's value_throttled lags)
    for v in values:
        t0, c0 = time.perf_counter(), time.thread_time()
        setattr(target, name, v)
        cpu.append((time.thread_time() - c0) * 1e3)
        wall.append((time.perf_counter() - t0) * 1e3)
        assert not scene.alert.visible, scene.alert.object
    scene.force_drag = None
    return {"wall_ms": float(np.median(wall)), "cpu_ms": float(np.median(cpu)), "n": len(wall)}


def _release(scene: Any, repeats: int, changed: str = "raster") -> dict[str, Any]:
    """Median wall/CPU ms of the full-resolution redraw after a drag (fresh states)."""
    wall, cpu = [], []
    for v in _fresh(0.001, 0.02, repeats, 0.0005):
        scene.force_drag = True
        scene.controls.Dr = v + 0.00025  # off the grid of the drag sweep: a fresh state
        scene.force_drag = None  # released
        t0, c0 = time.perf_counter(), time.thread_time()
        scene.refresh({changed})
        cpu.append((time.thread_time() - c0) * 1e3)
        wall.append((time.perf_counter() - t0) * 1e3)
    return {"wall_ms": float(np.median(wall)), "cpu_ms": float(np.median(cpu)), "n": len(wall)}


def bench(repeats: int, only: str | None = None) -> list[dict[str, Any]]:
    rows = []
    for slug, inflow in SCENES:
        if only not in (None, slug):
            continue
        c = Controls()
        scene = scene_spec(slug).load()(c)
        doc = _ServerDoc()
        with set_curdoc(doc):
            scene.activate()
            c.Dr = 0.002  # compile / load the kernels once, outside the timings
            c.Dr = 0.0
            base = _drag(scene, c, inflow, _fresh(0.1, 0.9, repeats, 0.005))
            drag_dr = _drag(scene, c, "Dr", _fresh(0.0005, 0.03, repeats, 0.0005))
            c.Dr = 0.002
            drag_x = _drag(scene, c, inflow, [v + 0.0025 for v in _fresh(0.1, 0.9, repeats, 0.005)])
            cells_drag = scene.diffusion_result["n"]
            rel = _release(scene, max(5, repeats // 3))
            cells_full = scene.diffusion_result["n"]
        rows.append({
            "scene": slug, "baseline": base, "drag_Dr": drag_dr, f"drag_{inflow}_at_Dr": drag_x,
            "release": rel, "cells_drag": cells_drag, "cells_release": cells_full,
            "ratio_drag_Dr": drag_dr["wall_ms"] / base["wall_ms"],
        })  # fmt: skip
    if only in (None, "breaking"):
        rows.append(bench_breaking(repeats))
    return rows


class _Timed:
    """Wraps the overlay's ``update``: wall/CPU ms of each call (the overlay's own share)."""

    def __init__(self, fn: Any) -> None:
        self.fn, self.wall, self.cpu = fn, [], []

    def __call__(self, *a: Any, **k: Any) -> Any:
        t0, c0 = time.perf_counter(), time.thread_time()
        out = self.fn(*a, **k)
        self.cpu.append((time.thread_time() - c0) * 1e3)
        self.wall.append((time.perf_counter() - t0) * 1e3)
        return out

    def take(self) -> dict[str, Any]:
        out = {"wall_ms": float(np.median(self.wall)), "cpu_ms": float(np.median(self.cpu)),
               "n": len(self.wall)}  # fmt: skip
        self.wall, self.cpu = [], []
        return out


def bench_breaking(repeats: int) -> dict[str, Any]:
    """The breaking-wave scene: γ dragged at D_r = 0 and 0.01, D_r dragged, the release."""
    c = Controls()
    scene = scene_spec("breaking").load()(c)
    timed = scene.diffusion.update = _Timed(scene.diffusion.update)
    with set_curdoc(_ServerDoc()):
        scene.activate()
        c.Dr = 0.01  # compile / load the kernels once, outside the timings
        c.Dr = 0.0
        gammas = _fresh(0.6, 0.95, repeats, 0.005)
        base = _drag(scene, c, "gamma", gammas)
        c.gamma = 0.9
        timed.take()
        drag_dr = _drag(scene, c, "Dr", _fresh(0.002, 0.03, repeats, 0.0005))
        overlay_dr = timed.take()
        c.Dr = 0.01
        timed.take()
        drag_g = _drag(scene, c, "gamma", [v + 0.0025 for v in gammas])
        overlay_g = timed.take()
        grid_drag = scene.diffusion.result["n"]
        rel = _release(scene, max(5, repeats // 3), "refine")
        grid_full = scene.diffusion.result["n"]
    return {
        "scene": "breaking", "baseline": base, "drag_Dr": drag_dr, "drag_gamma_at_Dr": drag_g,
        "overlay_in_drag_Dr": overlay_dr, "overlay_in_drag_gamma": overlay_g,
        "release": rel, "cells_drag": "×".join(map(str, grid_drag[::-1])),
        "cells_release": "×".join(map(str, grid_full[::-1])),
        "ratio_drag_Dr": drag_dr["wall_ms"] / base["wall_ms"],
    }  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=25)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--only", choices=("homogeneous", "graded", "breaking"), default=None)
    args = ap.parse_args(argv)
    rows = bench(args.repeats, args.only)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    from segcore.numerics import kernels as K

    print(f"load average {load:.1f}, kernels {K.backend()}")
    for r in rows:
        for k, v in r.items():
            if isinstance(v, dict):
                print(
                    f"{r['scene']:12s} {k:22s} wall {v['wall_ms']:7.1f} ms  cpu {v['cpu_ms']:7.1f} ms"
                )
        print(f"{r['scene']:12s} cells drag/release {r['cells_drag']}/{r['cells_release']}, "
              f"drag D_r / baseline {r['ratio_drag_Dr']:.2f}")  # fmt: skip
    if args.json:
        args.json.write_text(json.dumps({"load": load, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
