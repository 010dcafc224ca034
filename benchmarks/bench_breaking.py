"""Server-side cost of one γ or D_r step of the breaking-wave scene (Gajjar et al. 2016, part 4).

Two measurements (not timed tests), each at the explorer's default parameters (Bagnold
profile, S_r = 0.5) and at fig. 12c of part 4 (lens-tail, γ = 0.9, linear profile α = 0.5,
S_r = 1), γ stepped by its slider step (0.005):

1. *Outside a server*, the full-resolution path: ``--steps`` updates alternating between two
   values of γ (``revisit``: after the first two, what a step draws is in the shared caches)
   and as many updates to fresh values (``fresh``: every step computes).  Each update's
   wall-clock (``perf_counter``) and CPU time of this thread (``thread_time``), the number of
   ``ColumnDataSource`` objects it changes and the bytes of the patch that Bokeh would send
   (the ``PATCH-DOC`` message of its document events, binary buffers included).
   D_r is stepped the same way (``D_r revisit from 0`` and ``from 0.005``: back and forth
   by its slider step, 0.0005; the relaxations are in the shared cache after the first two
   steps, so this is what a step costs beyond the relaxation).
2. *In a server session* (a stand-in document that runs its timeouts between the steps, as the
   event loop does when steps are 450 ms apart, like ``bench_browser.py``'s trials): ten
   steps right, ten left, three times; the step's time and the longest timeout callback (a
   prefetch turn), which is what an arriving message may wait for.

Usage::

    python benchmarks/bench_breaking.py [--steps 50] [--json results.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bokeh.document import Document  # noqa: E402
from bokeh.document.events import ColumnDataChangedEvent, ColumnsPatchedEvent  # noqa: E402
from bokeh.protocol import Protocol  # noqa: E402

from app.controls import Controls  # noqa: E402
from app.scenes.breaking import BreakingScene  # noqa: E402

#: (label, control values): the defaults, and fig. 12c of part 4.
CASES = [
    ("defaults (Bagnold, S_r = 0.5), γ = 0.9", {}),
    ("fig. 12c (linear α = 0.5, S_r = 1), γ = 0.9",
     {"family": "cubic", "alpha": 0.5, "Sr": 1.0, "profile": "linear"}),
]  # fmt: skip
STEP = 0.005
#: D_r's slider step, and the values D_r is stepped from (with the relaxations cached after
#: the first two steps: what a step to a relaxed value costs beyond the relaxation).
DR_STEP = 0.0005
DR_FROM = (0.0, 0.005)


def _patch_bytes(events: list[Any]) -> int:
    """Bytes of the PATCH-DOC message of ``events`` (header, metadata, content, buffers)."""
    if not events:
        return 0
    msg = Protocol().create("PATCH-DOC", events)
    n = len(msg.header_json) + len(msg.metadata_json) + len(msg.content_json)
    return n + sum(len(b.to_bytes()) for b in msg.buffers)


def _scene(values: dict[str, Any], doc: Document) -> tuple[BreakingScene, list[Any]]:
    c = Controls()
    c.param.update(**{"gamma": 0.9, **values})
    s = BreakingScene(c)
    for f in s.figures:
        doc.add_root(f)
    events: list[Any] = []
    doc.on_change(events.append)
    return s, events


def bench_steps(
    values: dict[str, Any], steps: int, revisit: bool, control: str = "gamma",
    centre: float = 0.9, step: float = -STEP,
) -> dict[str, Any]:  # fmt: skip
    """Median cost of one update of ``control`` outside a server (full resolution): back and
    forth between ``centre`` and ``centre`` + ``step`` (``revisit``), or to fresh values."""
    s, events = _scene({**values, control: centre}, Document())
    s.activate()
    c = s.controls
    if revisit:
        seq = [round(centre + step, 6) if k % 2 == 0 else centre for k in range(steps)]
    else:  # fresh values between the slider's steps: none is cached
        seq = [round(centre - 0.001 * (k + 1) - 0.0001 * (k % 7), 6) for k in range(steps)]
    wall, cpu, changed, size = [], [], [], []
    for g in seq:
        events.clear()
        t0, c0 = time.perf_counter(), time.thread_time()
        setattr(c, control, g)
        cpu.append((time.thread_time() - c0) * 1e3)
        wall.append((time.perf_counter() - t0) * 1e3)
        assert not s.alert.visible, s.alert.object
        kinds = (ColumnDataChangedEvent, ColumnsPatchedEvent)
        changed.append(len({id(e.model) for e in events if isinstance(e, kinds)}))
        size.append(_patch_bytes(list(events)))
    return {
        "wall_ms": statistics.median(wall),
        "cpu_ms": statistics.median(cpu),
        "sources_changed": statistics.median(changed),
        "patch_bytes": statistics.median(size),
    }


def bench_served(values: dict[str, Any], rounds: int = 3) -> dict[str, Any]:
    """γ steps in a server session, the timeouts (prefetch, deferred text) run in between."""
    from panel.io.state import set_curdoc

    from tests.app.fakes import FakeServerDoc

    doc = FakeServerDoc()
    s, _ = _scene(values, doc)
    wall, cpu, turns = [], [], []
    with set_curdoc(doc):
        s.activate()
        doc.timeouts.clear()
        g = s.controls.gamma
        for k in range(20 * rounds):
            g = round(g + (STEP if k % 20 < 10 else -STEP), 6)
            t0, c0 = time.perf_counter(), time.thread_time()
            s.controls.gamma = g
            cpu.append((time.thread_time() - c0) * 1e3)
            wall.append((time.perf_counter() - t0) * 1e3)
            assert not s.alert.visible, s.alert.object
            while doc.timeouts:
                t1 = time.perf_counter()
                doc.timeouts.pop(0)()
                turns.append((time.perf_counter() - t1) * 1e3)
    return {
        "wall_ms": statistics.median(wall),
        "wall_p95_ms": float(np.percentile(wall, 95)),
        "cpu_ms": statistics.median(cpu),
        "turns": len(turns),
        "longest_turn_ms": max(turns, default=0.0),
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    load = [os.getloadavg()]
    rows = []
    for label, values in CASES:
        for mode in ("revisit", "fresh"):
            rows.append({"case": label, "mode": mode,
                         **bench_steps(values, args.steps, mode == "revisit")})  # fmt: skip
        rows.append({"case": label, "mode": "served", **bench_served(values)})
        for dr in DR_FROM:  # D_r steps to relaxed values (the relaxations in the cache)
            rows.append({"case": label, "mode": f"D_r revisit from {dr:g}",
                         **bench_steps(values, args.steps, True, "Dr", dr, DR_STEP)})  # fmt: skip
    load.append(os.getloadavg())
    print(f"\nload average before {load[0]}, after {load[1]}\n")
    print("| case | mode | median wall (ms) | median CPU (ms) | sources changed | patch (bytes) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        extra = (
            f"{r['sources_changed']:g} | {r['patch_bytes']:.0f}"
            if "patch_bytes" in r
            else f"p95 {r['wall_p95_ms']:.1f} ms | longest timeout {r['longest_turn_ms']:.1f} ms"
        )
        print(f"| {r['case']} | {r['mode']} | {r['wall_ms']:.1f} | {r['cpu_ms']:.1f} | {extra} |")
    if args.json:
        args.json.write_text(json.dumps({"load_average": load, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
