"""Browser slider-to-redraw latency of each scene against a one-slider, one-curve Panel app.

Both apps are served in the same run (``panel serve``) and driven by headless chromium
(/usr/bin/chromium).  One trial, entirely inside the page:

1. every ``ColumnDataSource`` of the document gets a change listener, and so does every
   figure annotation (``Span``, ``Label``): a step that changes no source (graded's measured
   ratio moves two spans) is timed on those (``timed_on_marks`` counts such trials);
2. t₀ = ``performance.now()``; an ``ArrowRight``/``ArrowLeft`` key event is dispatched on the
   slider handle (one slider step, as a user's arrow key);
3. the page waits until the sources have stopped changing for 150 ms; the latency is the time
   from t₀ until the animation frame after the *last* source change has been rendered (the
   redraw that shows it: BokehJS paints in that frame's animation callbacks, after ours, so
   the end is taken by a message posted from our callback, which runs once the frame's
   rendering is done).  The start of that frame is reported too ("frame").

The explorer draws only the figures in the browser's window (``app.page.PageBridge``), so
every slider is measured at each scroll stop of its page (:func:`scroll_stops`: the top, then
one window further each time, to the bottom), the steps of a round shared among the stops;
at a stop where the slider changes nothing in view its steps count as "no redraw".

Every slider of every live scene (:data:`LIVE_SCENES`; the solver scenes start a background
run on a change instead, as do the cone's simulation sliders: ``ConeScene.live_sliders``) is
measured, in the order of the page's handles; the labels are read
from the scenes themselves.  In each round a slider takes as many steps right as back left, so
it ends where it began and the next slider of the page starts from the same state.  Sliders
that act only in another state are measured there (:data:`CONDITIONS`: α with the linear
profile, β with the exponential one, the profile station with D_r > 0); D_r is measured
both from its default 0 and from D_r > 0 (:data:`ALSO`).  A step
that redraws nothing (a slider at the end of its range) is
counted as "no redraw" (nothing changed within :data:`FIRST_CHANGE_MS`), not as a trial.

Each page is measured once it has rendered and settled (:func:`open_page`: no animation
frame held up by more than 50 ms for a second), for the baseline as for the explorer.

The explorer is served as the Docker image serves it (``--setup app/security.py``: off-loop
builds, the garbage-collection policy of ``app/heap.py``), one process. Trials are 450 ms
apart. An arrow key sends the slider's release (``value_throttled``) right after its value,
so every trial takes the full-resolution path (``app/scenes/drag.py``; the worst case). The
pages are measured in interleaved rounds so that the load of the shared machine hits all of
them alike. The goal: every slider's p95 within 1.3× of the baseline's p95 measured in the
same run. A second reference, the same one-curve app with the explorer's slider (no debounce
before the watcher runs, :class:`app.tuning.PromptFloatSlider`), shows what the scenes cost
beyond their slider.

Each p95 ratio comes with a 95 % bootstrap interval (:func:`p95_ratio_interval`): with 12–24
trials per slider a p95 rests on the one or two slowest steps, and the interval shows how far
the same code's ratio can move from run to run.  The JSON keeps every trial's latency and
scroll stop (``latencies_ms``, ``scroll``).

Usage::

    python benchmarks/bench_browser.py [--trials 24] [--json results.json]
        [--scenes flux,graded] [--sliders first] [--match 'γ|S_r']   # a subset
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
TRIAL_JS = """async ([index, key, quiet, wait]) => {
  function deep(root, sel, acc) {
    for (const el of root.querySelectorAll(sel)) acc.push(el);
    for (const el of root.querySelectorAll('*')) if (el.shadowRoot) deep(el.shadowRoot, sel, acc);
    return acc;
  }
  const handle = deep(document, '.noUi-handle', [])[index];
  // what a step redraws: the data sources; a step that changes none of them (graded's
  // measured ratio moves two spans) is timed on the figures' annotations instead (texts
  // beside the figures are set after the drag, Scene.set_text, for every slider alike)
  const srcs = [], marks = [];
  for (const doc of window.Bokeh.documents)
    for (const m of doc._all_models.values()) {
      if (m.change === undefined) continue;
      if (m.data !== undefined && m.selected !== undefined) srcs.push(m);
      else if (m.type === 'Span' || m.type === 'Label') marks.push(m);
    }
  const channels = [];
  const track = () => {
    const st = {last: null, frame: null, painted: null, first: null, n: 0};
    st.mark = () => {
      st.last = performance.now();
      st.n += 1;
      if (st.first === null) st.first = st.last;
      st.painted = null;
      requestAnimationFrame(() => {
        st.frame = performance.now();
        // a task posted now runs after this frame's rendering (BokehJS paints in it too)
        const ch = new MessageChannel();
        channels.push(ch);  // kept until the trial ends
        ch.port1.onmessage = () => { st.painted = performance.now(); };
        ch.port2.postMessage(0);
      });
    };
    return st;
  };
  const bySrc = track(), byMark = track();
  for (const s of srcs) s.change.connect(bySrc.mark);
  for (const m of marks) m.change.connect(byMark.mark);
  const t0 = performance.now();
  handle.dispatchEvent(new KeyboardEvent('keydown', {key: key, bubbles: true}));
  const deadline = t0 + 8000;
  const st = () => (bySrc.last !== null ? bySrc : byMark);
  while (performance.now() < deadline) {
    await new Promise(r => setTimeout(r, 10));
    const c = st();
    // quiet for a while, and the frame showing the last change rendered (on a heavy page
    // that frame can come later than the quiet spell)
    if (c.last !== null && performance.now() - c.last > quiet && c.painted !== null) break;
    if (c.last === null && performance.now() - t0 > wait) break;  // nothing redrawn
  }
  for (const s of srcs) s.change.disconnect(bySrc.mark);
  for (const m of marks) m.change.disconnect(byMark.mark);
  const c = st();
  if (c.last === null || c.frame === null || c.painted === null) return null;
  return { latency: c.painted - t0, frame: c.frame - t0, first_change: c.first - t0,
           last_change: c.last - t0, changes: c.n, sources: c === bySrc ? 1 : 0 };
}"""


#: The scenes whose sliders redraw live (the others start a background run on a change).
LIVE_SCENES = ("flux", "homogeneous", "graded", "breaking", "cone")

#: Run in a subprocess: the labels of each scene's sliders, in the order of their handles.
ENUMERATE = """
import json, sys
import panel as pn
from app.scenes import SCENES
from app.shell import Explorer
from app.tuning import LiveSlider
kinds = (LiveSlider, pn.widgets.EditableFloatSlider, pn.widgets.EditableIntSlider,
         pn.widgets.FloatSlider, pn.widgets.IntSlider)
out = {}
for spec in SCENES:
    if spec.slug not in sys.argv[1:]:
        continue
    ex = Explorer()
    scene = ex.ensure(spec.slug)
    # an editable slider's own slider and text box are unnamed; one handle per named slider
    found = pn.Column(*scene.sidebar()).select(lambda w: isinstance(w, kinds) and bool(w.name))
    # a scene may name the sliders that redraw at once (the others feed a background run)
    live = getattr(scene, "live_sliders", None)
    live = None if live is None else {scene.param[n].label for n in live}
    out[spec.slug] = [[w.name, live is None or w.name in live] for w in found]
print(json.dumps(out))
"""


def slider_labels(slugs: list[str], root: Path = ROOT) -> dict[str, list[tuple[str, bool]]]:
    """``{scene: [(slider label, redraws at once), ...]}`` in the order of the page's handles."""
    env = dict(os.environ, PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run(
        [sys.executable, "-c", ENUMERATE, *slugs],
        cwd=root, env=env, check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    return json.loads(out.strip().splitlines()[-1])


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
    if target == "app" and (root / "app" / "security.py").exists():
        argv += ["--setup", "app/security.py"]  # served as the Docker image serves it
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


#: A step with no source change this long after the key press redrew nothing (ms).
FIRST_CHANGE_MS = 2500


#: Inside the page: resolves once the main thread has let every animation frame through
#: within ``gap`` ms for ``quiet`` ms in a row (the page has finished rendering), or after
#: ``limit`` ms; the milliseconds waited.
SETTLED_JS = """([quiet, gap, limit]) => new Promise((resolve) => {
  const t0 = performance.now();
  let last = t0, since = t0;
  const tick = (now) => {
    if (now - last > gap) since = now;
    last = now;
    if (now - since >= quiet || now - t0 >= limit) resolve(now - t0);
    else requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
})"""


def open_page(page: Any, url: str) -> float:
    """Load ``url`` and wait until its Bokeh document has rendered and settled.

    A heavy page (the cone's eleven figures) goes on building views for seconds after the
    network is idle; a step taken meanwhile would time the page's rendering, not the
    slider.  So, for every page alike, the wait ends once no animation frame has been held
    up by more than 50 ms for a second (at most 20 s), then 500 ms more.  Returns the
    milliseconds the settling took.
    """
    page.goto(url, wait_until="networkidle")
    page.wait_for_function("() => window.Bokeh && window.Bokeh.documents.length > 0")
    page.wait_for_timeout(500)
    waited = float(page.evaluate(SETTLED_JS, [1000, 50, 20000]))
    page.wait_for_timeout(500)
    return waited


#: Inside the page: the scroll offsets that together show the whole page, one window apart
#: (the template's main column scrolls, not the document).
SCROLL_STOPS_JS = """() => {
  const m = document.querySelector('#main') || document.scrollingElement;
  const h = m.clientHeight, top = Math.max(0, m.scrollHeight - h), out = [];
  for (let y = 0; y < top; y += h) out.push(y);
  if (!out.length || top - out[out.length - 1] > h / 2) out.push(top);
  return out;
}"""

#: Inside the page: scroll the main column to ``y``.
SCROLL_TO_JS = """(y) => {
  const m = document.querySelector('#main') || document.scrollingElement;
  m.scrollTop = y;
  return m.scrollTop;
}"""


def scroll_stops(page: Any) -> list[int]:
    """The scroll offsets of :data:`SCROLL_STOPS_JS` (the first is the top of the page)."""
    return [int(y) for y in page.evaluate(SCROLL_STOPS_JS)]


def scroll_to(page: Any, y: int) -> None:
    """Scroll to ``y`` and let the figures that came into view be drawn (the explorer draws
    only the figures in the window: ``app.page.PageBridge``)."""
    page.evaluate(SCROLL_TO_JS, y)
    page.wait_for_timeout(900)


def measure(page: Any, index: int, trials: int, gap_ms: int) -> tuple[list[dict[str, float]], int]:
    """``trials`` steps of handle ``index`` (half right, then as many left: the slider ends
    where it began, so the next slider of the page is measured from the same state); the
    trials and how many steps redrew nothing (at the end of the range, say)."""
    out, silent = [], 0
    for i in range(trials):
        key = "ArrowRight" if i < (trials + 1) // 2 else "ArrowLeft"
        r = page.evaluate(TRIAL_JS, [index, key, 150, FIRST_CHANGE_MS])
        if r is None:
            silent += 1
        else:
            out.append({k: float(v) for k, v in r.items()})
        page.wait_for_timeout(gap_ms)
    return out, silent


#: One page of the benchmark: (label prefix, URL, [(slider label, handle index), ...]).
Page = tuple[str, str, list[tuple[str, int]]]


#: Bootstrap resamples of :func:`p95_ratio_interval`, and its seed (the same interval for
#: the same trials).
BOOTSTRAP = (4000, 20261225)


def p95_ratio_interval(
    lat: Any, base: Any, level: float = 0.95, resamples: int = BOOTSTRAP[0],
    seed: int = BOOTSTRAP[1],
) -> tuple[float, float]:  # fmt: skip
    """A ``level`` bootstrap interval of ``p95(lat) / p95(base)``.

    Both samples are resampled with replacement, independently (the slider's trials and the
    baseline's come from different pages of the same rounds); the interval is the
    percentile interval of the resampled ratios.  With 12–24 trials a p95 is close to the
    sample's largest values, so one slow step moves it a lot: a ratio whose interval holds
    1.3 is not distinguished from the goal by that many trials, either way.
    """
    a, b = np.asarray(lat, dtype=float), np.asarray(base, dtype=float)
    if a.size == 0 or b.size == 0 or not (0.0 < level < 1.0):
        return (float("nan"), float("nan"))
    rng = np.random.default_rng(seed)
    ra = np.percentile(rng.choice(a, (resamples, a.size)), 95, axis=1)
    rb = np.percentile(rng.choice(b, (resamples, b.size)), 95, axis=1)
    lo, hi = np.percentile(ra / rb, [50 * (1 - level), 50 * (1 + level)])
    return (float(lo), float(hi))


def _summary(a: list[dict[str, float]], silent: int, base: dict[str, Any]) -> dict[str, Any]:
    lat = np.asarray([r["latency"] for r in a]) if a else np.asarray([np.nan])
    med, p95 = float(np.median(lat)), float(np.percentile(lat, 95))
    return {
        "median_ms": med,
        "p90_ms": float(np.percentile(lat, 90)),
        "p95_ms": p95,
        "n": len(a),
        "silent": silent,
        "ratio_to_baseline": med / base["median"],
        "p95_ratio_to_baseline": p95 / base["p95"],
        "p95_ratio_interval": list(p95_ratio_interval(lat[np.isfinite(lat)], base["trials"])),
        # every trial, in the order taken, with its scroll stop (for the tails' analysis)
        "latencies_ms": [round(float(r["latency"]), 1) for r in a],
        "scroll": [int(r.get("scroll", 0)) for r in a],
        "ratio_to_prompt_baseline": med / base["prompt"],
        # where the time goes: key press → first source change (widget, websocket, server
        # update, message), first → last change (the message's models applied), last change →
        # frame (the redraw) → rendered
        **{
            f"{k}_ms": float(np.median([r[k] for r in a])) if a else float("nan")
            for k in ("first_change", "last_change", "frame")
        },
        "changes": float(np.median([r["changes"] for r in a])) if a else float("nan"),
        # steps that changed no data source, timed on the annotations and texts they moved
        "timed_on_marks": int(sum(1 for r in a if not r.get("sources", 1))),
    }


#: Sliders that act only in another state of the scene, and the query that puts it there.
CONDITIONS = (
    ("α (linear profile", "profile=linear"),
    ("β (exponential profile", "profile=exponential"),
    ("profile station x", "Dr=0.005"),
)


#: Sliders measured a second time in another state, besides their default one: D_r from
#: D_r > 0 (its steps then stay above 0, where the default state's steps show or hide the
#: station's profile figure each time).
ALSO = (("D_r (diffusive remixing", "Dr=0.005"),)


def _query_of(label: str) -> str:
    return next((q for prefix, q in CONDITIONS if label.startswith(prefix)), "")


def _also_in(label: str, query: str) -> bool:
    return any(label.startswith(prefix) and q == query for prefix, q in ALSO)


def _pages(args: argparse.Namespace, pa: int) -> list[Page]:
    """The explorer's pages to measure: every slider of every chosen scene, each in a state
    where it acts (α with the linear profile, the station with D_r > 0, ...)."""
    slugs = [s.strip() for s in args.scenes.split(",") if s.strip()]
    labels = slider_labels(slugs)
    pages = []
    for slug in slugs:
        sliders = [(lab, i) for i, (lab, live) in enumerate(labels.get(slug, [])) if live]
        if args.sliders == "first":
            sliders = sliders[:1]
        if args.match:  # any of the |-separated substrings
            wanted = [m for m in args.match.split("|") if m]
            sliders = [(lab, i) for lab, i in sliders if any(m in lab for m in wanted)]
        queries = [_query_of(lab) for lab, _ in sliders]
        queries += [q for lab, _ in sliders for prefix, q in ALSO if lab.startswith(prefix)]
        for query in dict.fromkeys(queries):
            chosen = [(lab, i) for lab, i in sliders
                      if _query_of(lab) == query or _also_in(lab, query)]  # fmt: skip
            url = f"http://127.0.0.1:{pa}/app?scene={slug}" + (f"&{query}" if query else "")
            pages.append((slug + (f" ({query})" if query else ""), url, chosen))
    return pages


def _table(results: dict[str, dict[str, Any]]) -> str:
    rows = [
        "| app | slider | median (ms) | p95 (ms) | trials | no redraw | median / baseline "
        "| p95 / baseline p95 | its 95 % interval | p95 goal (≤ 1.3×) | first change (ms) "
        "| last change (ms) | frame starts (ms) | source changes |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, r in results.items():
        app, _, slider = label.partition(" · ")
        met = "yes" if r["p95_ratio_to_baseline"] <= 1.3 else "**no**"
        lo, hi = r["p95_ratio_interval"]
        rows.append(
            f"| {app} | {slider} | {r['median_ms']:.0f} | {r['p95_ms']:.0f} | {r['n']} "
            f"| {r['silent']} | {r['ratio_to_baseline']:.2f} | {r['p95_ratio_to_baseline']:.2f} "
            f"| {lo:.2f}–{hi:.2f} | {met} | {r['first_change_ms']:.0f} | {r['last_change_ms']:.0f} "
            f"| {r['frame_ms']:.0f} | {r['changes']:.0f} |"
        )
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> None:
    from playwright.sync_api import sync_playwright

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=24, help="steps per slider (all rounds)")
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument(
        "--scenes", default=",".join(LIVE_SCENES),
        help=f"comma-separated scene slugs (default: the live ones, {','.join(LIVE_SCENES)})",
    )  # fmt: skip
    ap.add_argument("--sliders", choices=("all", "first"), default="all")
    ap.add_argument(
        "--match", default="",
        help="only the sliders whose label contains this (alternatives separated by '|')",
    )  # fmt: skip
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
    pb, pa, pp = free_port(), free_port(), free_port()
    procs = [serve(str(tmp / "baseline.py"), pb), serve("app", pa)]
    procs.append(serve(str(tmp / "baseline_prompt.py"), pp))
    pages: list[Page] = [
        ("baseline (one slider, one curve)", f"http://127.0.0.1:{pb}/baseline", [("k", 0)]),
        ("baseline, prompt slider", f"http://127.0.0.1:{pp}/baseline_prompt", [("k", 0)]),
    ]
    scenes = _pages(args, pa)
    pages += scenes

    def variant(prefix: str, keep: Any, **serve_kw: Any) -> None:
        """Serve another explorer and measure ``keep``-selected scenes in the same rounds."""
        port = free_port()
        procs.append(serve("app", port, **serve_kw))
        pages.extend(
            (f"{prefix}: {slug}", url.replace(f":{pa}/", f":{port}/"), sl)
            for slug, url, sl in scenes
            if keep(slug.split()[0])
        )

    if args.compare is not None:
        variant("before", lambda slug: True, root=args.compare.resolve())
    if args.ablate_prefetch:  # the flux scene has no prefetch
        variant("no prefetch", lambda slug: slug != "flux",
                extra_env={"SEGCORE_EXPLORER_PREFETCH": "0"})  # fmt: skip
    if args.ablate_paint_fix:
        variant("no paint fix", lambda slug: True, extra_env={"SEGCORE_EXPLORER_PAINT_FIX": "0"})
    load = [os.getloadavg()[0]]
    samples: dict[str, list[dict[str, float]]] = {}
    silent: dict[str, int] = {}
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            # interleave the pages round by round so that machine load hits all of them alike;
            # in each round every slider of a page takes an even number of steps (right, then
            # back left), so each slider starts from the page's initial state
            rounds = 3
            per_round = max(2, 2 * round(args.trials / rounds / 2))
            for _ in range(rounds):
                for prefix, url, sliders in pages:
                    open_page(page, url)
                    # every slider at each scroll stop (the top of the page first): a scene
                    # draws only the figures in view, so each figure is measured where it
                    # is seen; the steps of a round are shared among the stops
                    stops = scroll_stops(page)
                    steps = max(2, 2 * round(per_round / len(stops) / 2))
                    for y in stops:
                        if y:
                            scroll_to(page, y)
                        for name, idx in sliders:
                            label = f"{prefix} · {name}"
                            got, quiet = measure(page, idx, steps, 450)
                            samples.setdefault(label, []).extend({**r, "scroll": y} for r in got)
                            silent[label] = silent.get(label, 0) + quiet
                load.append(os.getloadavg()[0])
            browser.close()
    finally:
        for pr in procs:
            pr.terminate()
            pr.wait(timeout=20)
    b = [r["latency"] for r in samples[f"{pages[0][0]} · k"]]
    base = {
        "median": float(np.median(b)),
        "p95": float(np.percentile(b, 95)),
        "prompt": float(np.median([r["latency"] for r in samples[f"{pages[1][0]} · k"]])),
        "trials": b,
    }
    results = {label: _summary(a, silent[label], base) for label, a in samples.items()}
    print("\n### Browser slider-to-redraw latency: every slider, p95 against the baseline's p95\n")
    print(f"load average (1 min) over the rounds: {', '.join(f'{x:.2f}' for x in load)}\n")
    print(_table(results))
    if args.json:
        out = {"load": load, "baseline": {k: v for k, v in base.items() if k != "trials"},
               "bootstrap": {"resamples": BOOTSTRAP[0], "seed": BOOTSTRAP[1]},
               "results": results}  # fmt: skip
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
