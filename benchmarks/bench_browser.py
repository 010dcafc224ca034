"""Browser slider-to-redraw latency of each scene against a one-slider, one-curve Panel app.

Both apps are served in the same run (``panel serve``) and driven by headless chromium
(/usr/bin/chromium).  One trial, entirely inside the page:

1. every ``ColumnDataSource`` of the document gets a change listener;
2. t₀ = ``performance.now()``; an ``ArrowRight``/``ArrowLeft`` key event is dispatched on the
   slider handle (one slider step, as a user's arrow key);
3. the page waits until the sources have stopped changing for 150 ms; the latency is the time
   from t₀ until the animation frame after the *last* source change has been rendered (the
   redraw that shows it: BokehJS paints in that frame's animation callbacks, after ours, so
   the end is taken by a message posted from our callback, which runs once the frame's
   rendering is done).  The start of that frame is reported too ("frame").

Trials are 450 ms apart, longer than the scenes' drag interval, so every trial takes the full
resolution path (the worst case).  The targets are measured in interleaved rounds so that the
load of the shared machine hits all of them alike.  The goal is a scene median within 1.3× of
the baseline median measured in the same run.  A second reference, the same one-curve app with
the explorer's slider (no debounce before the watcher runs, :class:`app.scenes.base.
PromptFloatSlider`), shows what the scenes cost beyond their slider ("ratio to prompt
baseline").

Usage::

    python benchmarks/bench_browser.py [--trials 30] [--json results.json] [--only flux,graded]
        [--compare DIR]   # DIR/app: an earlier version, measured in the same rounds
        [--ablate-prefetch]   # the same explorer without the neighbour prefetch
        [--ablate-paint-fix]  # the same explorer with BokehJS unpatched (tuning.PAINT_FIX_JS)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]

BASELINE = """
import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource
from bokeh.plotting import figure

pn.extension()
x = np.linspace(0, 1, 400)
src = ColumnDataSource({"x": x, "y": np.sin(2 * np.pi * x)})
fig = figure(height=340, sizing_mode="stretch_width", title="baseline")
fig.line("x", "y", source=src)
slider = pn.widgets.FloatSlider(name="k", start=0.0, end=1.0, step=0.005, value=0.5)
def _update(e):
    src.data = {"x": x, "y": np.sin(2 * np.pi * (1 + 4 * e.new) * x)}
slider.param.watch(_update, "value")
pn.template.BootstrapTemplate(title="baseline", sidebar=[slider], main=[pn.pane.Bokeh(fig)]).servable()
"""

#: The same app with the explorer's slider (no 20 ms debounce before the watcher runs): a
#: like-for-like reference for what the scenes add beyond their slider.
BASELINE_PROMPT = BASELINE.replace(
    "slider = pn.widgets.FloatSlider(",
    "class PromptFloatSlider(pn.widgets.FloatSlider):\n    _debounce = 0\n"
    "slider = PromptFloatSlider(",
)

#: Inside the page: one slider step and the time until the last redraw it causes.
TRIAL_JS = """async ([index, key, quiet]) => {
  function deep(root, sel, acc) {
    for (const el of root.querySelectorAll(sel)) acc.push(el);
    for (const el of root.querySelectorAll('*')) if (el.shadowRoot) deep(el.shadowRoot, sel, acc);
    return acc;
  }
  const handle = deep(document, '.noUi-handle', [])[index];
  const srcs = [];
  for (const doc of window.Bokeh.documents)
    for (const m of doc._all_models.values())
      if (m.data !== undefined && m.change !== undefined && m.selected !== undefined) srcs.push(m);
  let last = null, frame = null, painted = null, first = null, n = 0;
  const mark = () => {
    last = performance.now();
    n += 1;
    if (first === null) first = last;
    painted = null;
    requestAnimationFrame(() => {
      frame = performance.now();
      // a task posted now runs after this frame's rendering (BokehJS paints in it too)
      const ch = new MessageChannel();
      ch.port1.onmessage = () => { painted = performance.now(); };
      ch.port2.postMessage(0);
    });
  };
  for (const s of srcs) s.change.connect(mark);
  const t0 = performance.now();
  handle.dispatchEvent(new KeyboardEvent('keydown', {key: key, bubbles: true}));
  const deadline = t0 + 8000;
  while (performance.now() < deadline) {
    await new Promise(r => setTimeout(r, 10));
    if (last !== null && performance.now() - last > quiet) break;
  }
  for (const s of srcs) s.change.disconnect(mark);
  if (last === null || frame === null || painted === null) return null;
  return { latency: painted - t0, frame: frame - t0, first_change: first - t0,
           last_change: last - t0, changes: n };
}"""


def serve(
    target: str, port: int, root: Path = ROOT, extra_env: dict[str, str] | None = None
) -> subprocess.Popen[bytes]:
    env = dict(os.environ)
    env.update(extra_env or {})
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    if root != ROOT:  # another copy of the explorer (A/B against an earlier version)
        env["PYTHONPATH"] = str(root) + os.pathsep + env.get("PYTHONPATH", "")
    argv = [
        "panel",
        "serve",
        target,
        "--address",
        "127.0.0.1",
        "--port",
        str(port),
        "--liveness",
        "--allow-websocket-origin",
        f"127.0.0.1:{port}",
    ]
    proc = subprocess.Popen(
        argv, cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    for _ in range(300):
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=3):
                return proc
        except OSError:
            time.sleep(0.3)
    raise RuntimeError(f"{target} did not start")


def free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def measure(page: Any, url: str, index: int, trials: int, gap_ms: int) -> list[dict[str, float]]:
    page.goto(url, wait_until="networkidle")
    page.wait_for_function("() => window.Bokeh && window.Bokeh.documents.length > 0")
    page.wait_for_timeout(1500)
    out = []
    for i in range(trials):
        key = "ArrowRight" if (i // 10) % 2 == 0 else "ArrowLeft"
        r = page.evaluate(TRIAL_JS, [index, key, 150])
        if r is not None:
            out.append({k: float(v) for k, v in r.items()})
        page.wait_for_timeout(gap_ms)
    return out


def main(argv: list[str] | None = None) -> None:
    from playwright.sync_api import sync_playwright

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument(
        "--only", default="", help="comma-separated subset of baseline,flux,homogeneous,graded"
    )
    ap.add_argument(
        "--compare",
        type=Path,
        default=None,
        help="directory holding another copy of app/ (e.g. `git archive <rev> app | tar -x`), "
        "served alongside and measured in the same interleaved rounds as 'before: …'",
    )
    ap.add_argument(
        "--ablate-prefetch",
        action="store_true",
        help="also serve the explorer with SEGCORE_EXPLORER_PREFETCH=0 (no precomputed "
        "neighbouring steps) and measure it in the same rounds as 'no prefetch: …'",
    )
    ap.add_argument(
        "--ablate-paint-fix",
        action="store_true",
        help="also serve the explorer with SEGCORE_EXPLORER_PAINT_FIX=0 (BokehJS unpatched) "
        "and measure it in the same rounds as 'no paint fix: …'",
    )
    args = ap.parse_args(argv)

    tmp = Path(tempfile.mkdtemp())
    (tmp / "baseline.py").write_text(BASELINE)
    (tmp / "baseline_prompt.py").write_text(BASELINE_PROMPT)
    pb, pa = free_port(), free_port()
    procs = [serve(str(tmp / "baseline.py"), pb), serve("app", pa)]
    pp = free_port()
    procs.append(serve(str(tmp / "baseline_prompt.py"), pp))
    # (label, url, slider handle index in the sidebar)
    targets = [
        ("baseline (one slider, one curve)", f"http://127.0.0.1:{pb}/baseline", 0),
        ("baseline, prompt slider", f"http://127.0.0.1:{pp}/baseline_prompt", 0),
        ("flux (γ)", f"http://127.0.0.1:{pa}/app?scene=flux", 0),
        ("homogeneous (φ₀)", f"http://127.0.0.1:{pa}/app?scene=homogeneous", 1),
        ("graded (ψ_A)", f"http://127.0.0.1:{pa}/app?scene=graded", 1),
    ]
    if args.only:
        keep = {k.strip() for k in args.only.split(",")} | {"baseline", "baseline,"}
        targets = [t for t in targets if t[0].split()[0] in keep]
    scenes = targets[2:]  # (label, url, handle) of the explorer's scenes

    def variant(prefix: str, keep: Any, **serve_kw: Any) -> None:
        """Serve another explorer and measure ``keep``-selected scenes in the same rounds."""
        port = free_port()
        procs.append(serve("app", port, **serve_kw))
        targets.extend(
            (f"{prefix}: {label}", url.replace(f":{pa}/", f":{port}/"), idx)
            for label, url, idx in scenes
            if keep(label)
        )

    if args.compare is not None:
        variant("before", lambda label: True, root=args.compare.resolve())
    if args.ablate_prefetch:  # the flux scene has no prefetch
        variant(
            "no prefetch",
            lambda label: not label.startswith("flux"),
            extra_env={"SEGCORE_EXPLORER_PREFETCH": "0"},
        )
    if args.ablate_paint_fix:
        variant("no paint fix", lambda label: True, extra_env={"SEGCORE_EXPLORER_PAINT_FIX": "0"})
    results: dict[str, dict[str, float]] = {}
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            # interleave the targets round by round so that machine load hits all of them alike
            samples: dict[str, list[dict[str, float]]] = {t[0]: [] for t in targets}
            rounds = 3
            for _ in range(rounds):
                for label, url, idx in targets:
                    samples[label] += measure(page, url, idx, max(args.trials // rounds, 3), 450)
            browser.close()
        base = float(np.median([r["latency"] for r in samples[targets[0][0]]]))
        prompt = float(np.median([r["latency"] for r in samples[targets[1][0]]]))
        for label, _, _ in targets:
            a = np.asarray([r["latency"] for r in samples[label]])
            results[label] = {
                "median_ms": float(np.median(a)),
                "p90_ms": float(np.percentile(a, 90)),
                "n": int(a.size),
                "ratio_to_baseline": float(np.median(a)) / base,
                "ratio_to_prompt_baseline": float(np.median(a)) / prompt,
                # where the time goes: key press → first source change (widget, websocket,
                # server update, message), first → last change (the message's models applied),
                # last change → frame (the redraw) → rendered
                "first_change_ms": float(np.median([r["first_change"] for r in samples[label]])),
                "last_change_ms": float(np.median([r["last_change"] for r in samples[label]])),
                "frame_ms": float(np.median([r["frame"] for r in samples[label]])),
                "changes": float(np.median([r["changes"] for r in samples[label]])),
            }
    finally:
        for pr in procs:
            pr.terminate()
            pr.wait(timeout=20)
    print("\n### Browser slider-to-redraw latency (goal: within 1.3× of the baseline, same run)\n")
    print(
        "| app | median (ms) | p90 (ms) | trials | ratio to baseline | ratio to prompt baseline "
        "| first change (ms) | last change (ms) | frame starts (ms) | source changes |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, r in results.items():
        print(
            f"| {label} | {r['median_ms']:.0f} | {r['p90_ms']:.0f} | {r['n']} "
            f"| {r['ratio_to_baseline']:.2f} | {r['ratio_to_prompt_baseline']:.2f} "
            f"| {r['first_change_ms']:.0f} "
            f"| {r['last_change_ms']:.0f} | {r['frame_ms']:.0f} | {r['changes']:.0f} |"
        )
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
