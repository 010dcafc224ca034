"""The Breaking-wave formation scene's run: 96 × 48 cells to t = 60 (part 4 (1.1)), animated.

Goal of the scene: the 2D solve of a forming breaking size-segregation wave reaches t = 60 on
2·48 × 48 cells in ≤ 3 s with the compiled kernels, and its frames reach the plot while it
runs.  Measured per structure (γ = 0, 0.65, 0.9 of figs 9 and 12, part 4), in one run:

- ``scene``: from the run's start (the scene activated headless) to its result on the plot,
  wall-clock and process CPU time (the run computes on a worker thread of this process);
  the number of frames drawn before the result;
- ``solve``: the same :func:`segcore.numerics.run_problem` call outside the scene (same
  run, no frames): the scene's own overhead is the difference.

The machine is shared: the load average is printed with the results.

Usage::

    python benchmarks/bench_wave_formation.py [--json results.json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from app.controls import Controls  # noqa: E402
from app.scenes.wave_formation import WaveFormationScene  # noqa: E402
from segcore.numerics.problems import run_problem  # noqa: E402

GAMMAS = (0.0, 0.65, 0.9)
N, T_END = 48, 60.0


def _scene_run(gamma: float) -> dict[str, Any]:
    s = WaveFormationScene(Controls())
    s.param.update(gamma=gamma, alpha=0.5, Sr=1.0, t_end=T_END, n=N)
    frames = []
    s.src_img.on_change("data", lambda attr, old, new: frames.append(s.result is None))
    t0, c0 = time.perf_counter(), time.process_time()
    s.activate()
    assert s.wait(600) and s.result is not None, s.alert.object
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    r = s.result
    return {"wall_s": wall, "cpu_s": cpu, "live_frames": sum(frames), "steps": r["steps"],
            "loop_s": r["runtime_s"], "l1": r["l1_error"]}  # fmt: skip


def _solve(gamma: float) -> dict[str, Any]:
    t0, c0 = time.perf_counter(), time.process_time()
    r = run_problem("breaking-wave", n=N, gamma=gamma, alpha=0.5, Sr=1.0, t=T_END,
                    snapshots=WaveFormationScene.n_frames)  # fmt: skip
    return {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
            "loop_s": r["runtime_s"], "backend": r["backend"]}  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    run_problem("breaking-wave", n=16, t=1.0, gamma=0.0)  # load the compiled kernels once
    rows = []
    for g in GAMMAS:
        load = os.getloadavg()[0]
        sc, so = _scene_run(g), _solve(g)
        rows.append({"gamma": g, "load": load, "scene": sc, "solve": so})
        print(f"γ = {g:4.2f} load {load:4.1f}: scene wall {sc['wall_s']:5.2f} s cpu "
              f"{sc['cpu_s']:5.2f} s ({sc['live_frames']} live frames, {sc['steps']} steps); "
              f"solve alone wall {so['wall_s']:5.2f} s cpu {so['cpu_s']:5.2f} s "
              f"[{so['backend']}]")  # fmt: skip
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
