"""Real-browser check of the live-layer design: a slider step repaints only overlays.

BokehJS paints a figure's primary canvas (grid, axes, title, legend, colour bar, static
curves) only when something on it changed; the explorer draws what a slider moves on the
overlay level over server-fitted axes, so an arrow-key step must repaint the overlay
canvases of the visible figures and never a primary canvas.  The check instruments
``PlotView._paint_primary``/``_paint_overlays`` in the page (BokehJS's own methods) and
counts calls per figure over a few steps.  A regression here (a colour bar sharing the
image's mapper, a legend entry of a live marker, an auto-ranging axis) costs the browser a
full repaint of every figure on every step.
"""

from __future__ import annotations

import pytest

from .conftest import PAGE_LOAD_MS, wait_for_bokeh
from .page_helpers import ARROW_STEP_JS

pytestmark = pytest.mark.browser

INSTRUMENT_JS = """() => {
  const PV = Bokeh.require("models/plots/plot").PlotView;
  window.__paints = {};
  window.__last_primary = performance.now();
  window.__last_paint = performance.now();
  const count = (kind) => function (...a) {
    const key = (this.model.title && this.model.title.text) || this.model.id;
    const c = (window.__paints[key] = window.__paints[key] || {primary: 0, overlays: 0});
    c[kind] += 1;
    if (kind === "primary") window.__last_primary = performance.now();
    window.__last_paint = performance.now();
    return this["__orig_" + kind].apply(this, a);
  };
  if (!PV.prototype.__orig_primary) {
    PV.prototype.__orig_primary = PV.prototype._paint_primary;
    PV.prototype.__orig_overlays = PV.prototype._paint_overlays;
    PV.prototype._paint_primary = count("primary");
    PV.prototype._paint_overlays = count("overlays");
  }
  return true;
}"""

#: True once every figure has finished its first paints (its TeX labels typeset and loaded:
#: each one a late full paint) and nothing was painted for ``quiet`` ms: no primary canvas
#: (``mark`` "__last_primary") or no canvas at all (``mark`` "__last_paint").
SETTLED_JS = """([quiet, mark]) => {
  const PV = Bokeh.require("models/plots/plot").PlotView;
  for (const v of Bokeh.index.all_views()) {
    if (v instanceof PV && !v.has_finished()) return false;
  }
  return performance.now() - window[mark] > quiet;
}"""


@pytest.mark.parametrize(
    ("query", "handle", "n_figures"),
    [
        ("scene=flux&gamma=0.9", 0, 3),  # γ
        ("scene=homogeneous&gamma=0.9&phi0=0.5&Sr=0.5", 1, 4),  # φ₀
        ("scene=graded&gamma=0.9&psiA=0.5&Sr=0.5", 1, 4),  # ψ_A
        # β moves only the (x, z) figure; its title names the profile, not β's value
        ("scene=graded&gamma=0.9&profile=exponential", 6, 1),
    ],
)
def test_slider_steps_repaint_only_overlays(page, explorer_url, query, handle, n_figures):
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    # tall enough for every figure of a scene to be in the window: the explorer redraws only
    # the figures in view (tests/browser/test_view_gating_browser.py tests that part)
    page.set_viewport_size({"width": 1400, "height": 4000})
    page.goto(f"{explorer_url}?{query}", wait_until="load", timeout=PAGE_LOAD_MS)
    wait_for_bokeh(page)
    page.evaluate(INSTRUMENT_JS)
    # the first paints, deferred text, the URL and MathJax's typesetting of the TeX labels
    # (a late full paint of each figure: seconds later on a busy machine) have settled
    page.wait_for_timeout(3000)
    page.wait_for_function(
        SETTLED_JS, arg=[1500, "__last_primary"], timeout=PAGE_LOAD_MS, polling=250
    )
    page.evaluate("() => { window.__paints = {}; }")
    for _ in range(4):  # steps 500 ms apart: each one takes the full-resolution path
        page.evaluate(ARROW_STEP_JS, [handle, "ArrowRight"])
        page.wait_for_timeout(500)
    paints = page.evaluate("() => window.__paints")
    live = {k: v for k, v in paints.items() if v["overlays"] > 0}
    assert len(live) >= n_figures, paints  # every figure of the scene followed the steps
    # named in full (the figures that repainted), not cut short in a long dict's repr
    assert not {k: v for k, v in paints.items() if v["primary"] != 0}, paints
    assert not errors, errors


UNPACKED_JS = """() => {
  const out = [];
  for (const d of Bokeh.documents) for (const m of d._all_models.values()) {
    if (m.type !== 'GlyphRenderer' || m.glyph.type !== 'MultiLine') continue;
    if (m.glyph.xs.transform == null) continue;
    const v = Bokeh.index.find_one(m);
    if (v == null) continue;
    const src = m.data_source, g = v.glyph;
    const start = Array.from(src.get_column('start')), stop = Array.from(src.get_column('stop'));
    const x0 = src.get_column('xs')[0] ?? [];
    const rows = [];
    for (let i = 0; i < g.xs.length; i++) {
      const a = g.xs.get(i), b = g.ys.get(i);
      rows.push({n: a.length, ny: b.length, first: a[0], last: a[a.length - 1],
                 want_first: x0[start[i]], want_last: x0[stop[i] - 1], want_n: stop[i] - start[i]});
    }
    out.push({kinds: Array.from(src.get_column('kind')), rows: rows});
  }
  return out;
}"""


def test_packed_feature_lines_unpack_per_kind_in_the_browser(page, explorer_url):
    """Each kind's row of the packed multi-line is its own slice (styles stay per kind)."""
    page.set_viewport_size({"width": 1400, "height": 1000})
    page.goto(
        f"{explorer_url}?scene=graded&gamma=0.9&psiA=0.5&Sr=0.5",
        wait_until="load",
        timeout=PAGE_LOAD_MS,
    )
    wait_for_bokeh(page)
    page.wait_for_timeout(1500)
    layers = page.evaluate(UNPACKED_JS)
    assert len(layers) == 2  # the (ξ, ψ) and (x, z) plots
    for layer in layers:
        assert {"shock", "semi-shock", "fan-edge", "characteristic"} <= set(layer["kinds"])
        for row in layer["rows"]:
            assert row["n"] == row["ny"] == row["want_n"] > 1
            assert row["first"] == row["want_first"] and row["last"] == row["want_last"]


PIXELS_JS = """() => {
  const out = {};
  for (const v of Bokeh.index.all_views ? Bokeh.index.all_views() : []) {
    if (v.model.type !== 'Plot' && v.model.type !== 'Figure') continue;
    if (!v.is_displayed) continue;
    const key = (v.model.title && v.model.title.text) || v.model.id;
    out[key] = v.export('png', false).canvas.toDataURL();
  }
  // the legends' entries are canvases of their own, outside the figure's export
  for (const v of Bokeh.index.all_views ? Bokeh.index.all_views() : []) {
    if (v.model.type !== 'Legend' || !v.plot_view.is_displayed) continue;
    const fig = (v.plot_view.model.title && v.plot_view.model.title.text) || v.plot_view.model.id;
    for (const e of v.entries) out[`${fig} / ${e.label}`] = e.glyph.canvas.toDataURL();
  }
  return out;
}"""

FIXED_JS = """() => {
  const P = Bokeh.require('models/plots/plot_canvas').PlotView.prototype;
  const V = Bokeh.require('core/visuals/visual').VisualProperties.prototype;
  const G = Bokeh.require('models/renderers/glyph_renderer').GlyphRendererView.prototype;
  return [!!P._segcore_overlay_check, !!V._segcore_no_css_values, !!G._segcore_still_element];
}"""

#: Watches every glyph renderer's own element (its shadow root: the position stylesheet)
#: and counts the changes; also how many of those elements hold more than stylesheets.
WATCH_RENDERER_ELEMENTS_JS = """() => {
  function deep(root, acc) {
    for (const el of root.querySelectorAll('*')) {
      if (el.classList && el.classList.contains('bk-GlyphRenderer')) acc.push(el);
      if (el.shadowRoot) deep(el.shadowRoot, acc);
    }
    return acc;
  }
  const els = deep(document, []).filter((el) => el.shadowRoot != null);
  window.__renderer_changes = 0;
  const obs = new MutationObserver((list) => { window.__renderer_changes += list.length; });
  for (const el of els)
    obs.observe(el.shadowRoot, {subtree: true, childList: true, characterData: true});
  const filled = els.filter((el) => [...el.shadowRoot.children].some(
    (c) => c.tagName !== 'STYLE' && c.tagName !== 'LINK')).length;
  return [els.length, filled];
}"""


@pytest.fixture(scope="module")
def unfixed_url():
    """The explorer served with BokehJS left as it is (``SEGCORE_EXPLORER_PAINT_FIX=0``)."""
    from .conftest import free_port, serve_app, stop

    port = free_port()
    proc = serve_app(port, env_extra={"SEGCORE_EXPLORER_PAINT_FIX": "0"})
    try:
        yield f"http://127.0.0.1:{port}/app"
    finally:
        stop(proc)


@pytest.mark.parametrize(
    ("query", "handle", "projector"),
    [
        # live legends; projector mode then restyles the figures and their legends
        ("scene=flux&gamma=0.9", 0, True),
        ("scene=graded&gamma=0.9&psiA=0.5&Sr=0.5", 1, False),
        ("scene=homogeneous&gamma=0.9", 0, False),
    ],
)
def test_paint_fixes_draw_the_same_pixels(
    page, explorer_url, unfixed_url, query, handle, projector
):
    """After the same slider steps, every figure and every legend entry is pixel-identical
    with and without the BokehJS fixes of ``tuning.PAINT_FIX_JS`` (skipped style rewrites,
    skipped layout checks on overlay-only paints, no CSS-variable lookups, renderer elements
    left in place); also after projector mode restyles the figures."""

    def steps(n: int) -> None:
        for _ in range(n):
            page.evaluate(ARROW_STEP_JS, [handle, "ArrowRight"])
            page.wait_for_timeout(500)
        # every figure has painted the last step, and nothing has painted for a second
        # (on a busy machine a step's redraw, or a deferred text, can come later than 500 ms)
        page.wait_for_function(
            SETTLED_JS, arg=[1000, "__last_paint"], timeout=PAGE_LOAD_MS, polling=250
        )

    shots = []
    for url, fixed in ((explorer_url, [True] * 3), (unfixed_url, [False] * 3)):
        page.set_viewport_size({"width": 1400, "height": 1000})
        page.goto(f"{url}?{query}", wait_until="load", timeout=PAGE_LOAD_MS)
        wait_for_bokeh(page)
        page.wait_for_timeout(6000)  # MathJax has typeset the TeX labels
        assert page.evaluate(FIXED_JS) == fixed
        page.evaluate(INSTRUMENT_JS)
        steps(3)
        if projector:
            page.locator(".bk-Checkbox", has_text="Projector mode").locator("input").check()
            page.wait_for_timeout(3000)
            steps(1)
        shots.append(page.evaluate(PIXELS_JS))
    fixed_shots, plain_shots = shots
    assert len(fixed_shots) >= 3 and set(fixed_shots) == set(plain_shots)
    assert any(" / " in key for key in fixed_shots)  # legend entries compared too
    for key, png in fixed_shots.items():
        assert png == plain_shots[key], key


@pytest.mark.parametrize("scene", ["cone", "flux"])
def test_paint_fixes_are_installed_on_pages_that_never_finish_rendering(page, explorer_url, scene):
    """The fixes reach every scene, also the cone's, whose collapsed cards hold figures that
    never finish rendering (so Bokeh's ``DocumentReady`` never fires there): the page's
    bridge installs them when it renders.  Before, the cone page ran unfixed all along."""
    page.set_viewport_size({"width": 1400, "height": 1000})
    page.goto(f"{explorer_url}?scene={scene}", wait_until="load", timeout=PAGE_LOAD_MS)
    wait_for_bokeh(page)
    seen = []
    for _ in range(20):  # within 5 s of the document's first render
        seen.append(page.evaluate(FIXED_JS))
        if seen[-1] == [True] * 3:
            break
        page.wait_for_timeout(250)
    assert seen[-1] == [True] * 3, seen


def test_slider_steps_leave_the_glyph_renderers_elements_alone(page, explorer_url, unfixed_url):
    """With the fixes a γ step of the flux scene rewrites no glyph renderer's position
    stylesheet (those elements are empty: the glyphs are on the canvas); plain BokehJS
    rewrites them on every step, each rewrite invalidating the page's styles before the
    next measurement (the live legends' ``getBoundingClientRect``)."""
    changes = {}
    for label, url in (("fixed", explorer_url), ("plain", unfixed_url)):
        page.set_viewport_size({"width": 1400, "height": 1000})
        page.goto(f"{url}?scene=flux", wait_until="load", timeout=PAGE_LOAD_MS)
        wait_for_bokeh(page)
        page.wait_for_timeout(3000)
        n_elements, filled = page.evaluate(WATCH_RENDERER_ELEMENTS_JS)
        assert n_elements >= 10 and filled == 0, (n_elements, filled)
        for key in ("ArrowRight", "ArrowLeft", "ArrowRight"):
            page.evaluate(ARROW_STEP_JS, [0, key])
            page.wait_for_timeout(600)
        changes[label] = page.evaluate("() => window.__renderer_changes")
    assert changes["fixed"] == 0 and changes["plain"] > 0, changes
