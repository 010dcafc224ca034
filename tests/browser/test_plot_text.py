"""Plot titles, axis labels, toolbars and prose equations fit, in every scene (issue 10, D, E, H).

Projector mode at 1920×1080 and 1366×768 and a phone at 390×844, every scene in turn:

- every title and axis label is painted inside its figure's canvas.  The canvas is the
  only witness: an init script wraps ``CanvasRenderingContext2D`` and records, per canvas,
  the box of every ``drawImage`` (BokehJS paints each MathJax title and label as an SVG
  image) and every ``fillText`` (plain text, measured with ``measureText``) since the
  canvas was last cleared, in device pixels through the context's transform (a y label
  is rotated); the test forgets the records and has every figure repaint before it
  looks.  A box beyond the canvas (by more than one CSS px) is text cut off;
- each figure's *Save* and *Reset* tools can be clicked (visible, not covered);
- projector mode at 1920×1080: the inset of fig. 9 (ξ_E, (5.8)) is not squashed.  Its
  frame must be at least 150 px high and at least 35 % as high as it is wide: the thesis
  draws it about 0.6 as high as wide, and at a third of that the curves of the four γ
  (which differ by a few per cent of the axis below φ₀ ≈ 0.8) merge into one line;
- phone: nothing of the prose is wider than the screen (the page does not scroll
  sideways) and each displayed equation ends inside the screen or scrolls in a box of
  its own that does (the two cases of ξ_F, (5.13)–(5.14), are wider than 390 px).
"""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import expect

from app.scenes import SCENES

from .page_helpers import PHONE, goto, wait_for_plots

pytestmark = pytest.mark.browser

ACTIVE = re.compile(r"\bbk-active\b")

#: Init script: what each canvas shows now (boxes in device px), see the module docstring.
PAINT_PROBE_JS = """(() => {
  const rec = new WeakMap(), all = new Set();
  window.__paintProbe = { rec, all };
  const P = CanvasRenderingContext2D.prototype;
  const list = (ctx) => {
    if (!rec.has(ctx.canvas)) { rec.set(ctx.canvas, []); all.add(ctx.canvas); }
    return rec.get(ctx.canvas);
  };
  const box = (ctx, x, y, w, h) => {
    const m = ctx.getTransform();
    const p = [[x, y], [x + w, y], [x, y + h], [x + w, y + h]].map(([a, b]) =>
      [m.a * a + m.c * b + m.e, m.b * a + m.d * b + m.f]);
    const xs = p.map((q) => q[0]), ys = p.map((q) => q[1]);
    return [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)];
  };
  const clear = P.clearRect;
  P.clearRect = function (x, y, w, h) {
    const [x0, y0, x1, y1] = box(this, x, y, w, h);
    if ((x1 - x0) * (y1 - y0) >= 0.9 * this.canvas.width * this.canvas.height) {
      list(this).length = 0;
    }
    return clear.apply(this, arguments);
  };
  const draw = P.drawImage;
  P.drawImage = function (img, ...a) {
    if (a.length === 4 || a.length === 8) {
      const [x, y, w, h] = a.length === 4 ? a : a.slice(4);
      list(this).push({ kind: 'image', box: box(this, x, y, w, h) });
    }
    return draw.call(this, img, ...a);
  };
  const fill = P.fillText;
  P.fillText = function (text, x, y) {
    const m = this.measureText(text);
    const l = m.actualBoundingBoxLeft, r = m.actualBoundingBoxRight;
    const up = m.actualBoundingBoxAscent, down = m.actualBoundingBoxDescent;
    list(this).push({ kind: 'text ' + String(text).slice(0, 40),
                      box: box(this, x - l, y - up, l + r, up + down) });
    return fill.apply(this, arguments);
  };
})();"""

#: JavaScript: the painted boxes that reach beyond their (visible) canvas, and counts.
CUT_TEXT_JS = """() => {
  const out = { cut: [], canvases: 0, images: 0 };
  for (const c of window.__paintProbe.all) {
    const r = c.getBoundingClientRect();
    if (!c.isConnected || r.width < 50 || r.height < 50) continue;  // hidden tab, gone
    out.canvases += 1;
    for (const it of window.__paintProbe.rec.get(c)) {
      if (it.kind === 'image') out.images += 1;
      const [x0, y0, x1, y1] = it.box;
      const tol = window.devicePixelRatio;  // one CSS px of anti-aliasing
      if (x0 < -tol || y0 < -tol || x1 > c.width + tol || y1 > c.height + tol) {
        out.cut.push(it.kind + ' [' + it.box.map(Math.round) + '] in ' + c.width + 'x' + c.height);
      }
    }
  }
  return out;
}"""

#: JavaScript: frame size (px) of the figure whose title starts with the argument.
FRAME_JS = """(start) => {
  for (const doc of window.Bokeh.documents) {
    for (const m of doc._all_models.values()) {
      if (m.type === 'Figure' && m.title && String(m.title.text).startsWith(start)) {
        return [m.inner_width, m.inner_height];
      }
    }
  }
  return null;
}"""

#: JavaScript: displayed equations of the prose that end beyond the screen, unless they
#: sit in a scroll box (overflow-x auto/scroll) that itself ends inside the screen.
WIDE_MATH_JS = """() => {
  const vw = window.innerWidth, out = [];
  let seen = 0;
  const scroller = (el) => {
    for (let p = el; p != null && p.nodeType === 1; p = p.parentElement) {
      const s = getComputedStyle(p);
      if ((s.overflowX === 'auto' || s.overflowX === 'scroll') && p.clientWidth > 0) return p;
    }
    return null;
  };
  const walk = (root) => {
    for (const el of root.querySelectorAll('mjx-container, .katex-display, .katex')) {
      const r = el.getBoundingClientRect();
      if (r.width === 0 || r.height === 0) continue;
      seen += 1;
      if (r.right <= vw + 0.5) continue;
      const box = scroller(el);
      if (box == null || box.getBoundingClientRect().right > vw + 0.5) {
        out.push(el.tagName + ' right=' + Math.round(r.right) + ' (' + el.textContent.slice(0, 30) + ')');
      }
    }
    for (const el of root.querySelectorAll('*')) if (el.shadowRoot) walk(el.shadowRoot);
  };
  walk(document);
  return { wide: out, seen };
}"""

#: Milliseconds for MathJax to typeset and the figures to fit their texts.
SETTLE_MS = 30000


def open_scene(page, index: int) -> None:
    """Click the scene's tab (unless it is the one shown) and wait for its plots."""
    tabs = page.locator(".bk-tab")
    if index:
        tabs.nth(index).click()
    expect(tabs.nth(index)).to_have_class(ACTIVE, timeout=90000)
    wait_for_plots(page, 90000)


#: JavaScript: forget what the canvases showed and have every figure repaint in full.
REPAINT_JS = """() => {
  for (const c of window.__paintProbe.all) window.__paintProbe.rec.get(c).length = 0;
  for (const v of Bokeh.index.query((v) => v.model != null && v.model.type === 'Figure')) {
    v.request_repaint();
  }
}"""


def assert_text_inside_canvases(page, slug: str) -> None:
    """Until :data:`SETTLE_MS` has passed: repaint every figure and look at what it drew.

    Passes as soon as a full repaint draws typeset text and nothing beyond a canvas; the
    last look is what the assertion reports.
    """
    deadline = SETTLE_MS
    info: dict = {}
    while deadline > 0:
        page.evaluate(REPAINT_JS)
        page.wait_for_timeout(700)
        deadline -= 700 + 300
        info = page.evaluate(CUT_TEXT_JS)
        if info["canvases"] > 0 and info["images"] > 0 and not info["cut"]:
            return
        page.wait_for_timeout(300)
    assert info["canvases"] > 0 and info["images"] > 0, (slug, info)  # typeset texts painted
    assert not info["cut"], (slug, info["cut"])


def assert_tools_clickable(page, slug: str) -> None:
    """Every figure of the scene shows its Save and Reset tools, ready to be clicked."""
    figs = page.locator(".bk-Figure")
    shown = 0
    for i in range(figs.count()):
        fig = figs.nth(i)
        b = fig.bounding_box()
        if b is None or b["width"] < 50 or b["height"] < 50:
            continue
        shown += 1
        for name in ("Save", "Reset"):
            tool = fig.locator(f'[title="{name}"]').first
            try:  # visible (not folded into the toolbar's overflow menu), stable, not covered
                tool.click(trial=True, timeout=5000)
            except Exception as exc:
                raise AssertionError(f"{slug}: figure {i}: no clickable {name} tool") from exc
            t = tool.bounding_box()
            assert t is not None and t["width"] > 5, (slug, i, name, t)
            assert b["x"] - 1 <= t["x"] and t["x"] + t["width"] <= b["x"] + b["width"] + 1, (
                slug,
                i,
                name,
                t,
                b,
            )
    assert shown, slug


@pytest.mark.parametrize("size", [(1920, 1080), (1366, 768)], ids=["1920x1080", "1366x768"])
def test_projector_titles_labels_and_tools_in_every_scene(browser, explorer_url, size):
    w, h = size
    ctx = browser.new_context(viewport={"width": w, "height": h})
    ctx.add_init_script(script=PAINT_PROBE_JS)
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene={SCENES[0].slug}&projector=true")
        for i, spec in enumerate(SCENES):
            open_scene(page, i)
            assert_text_inside_canvases(page, spec.slug)
            assert_tools_clickable(page, spec.slug)
    finally:
        ctx.close()


def test_projector_fig9_inset_keeps_its_aspect_at_1920(browser, explorer_url):
    ctx = browser.new_context(viewport={"width": 1920, "height": 1080})
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene=homogeneous&projector=true")
        page.wait_for_function(f"() => ({FRAME_JS})('Inset of fig. 9') !== null", timeout=60000)
        page.wait_for_timeout(1500)  # the texts fitted, the layout settled
        width, height = page.evaluate(FRAME_JS, "Inset of fig. 9")
        assert width > 300, width  # half of the main area, not a phone column
        assert height >= 150 and height >= 0.35 * width, (width, height)
    finally:
        ctx.close()


def test_phone_prose_equations_and_plot_text_fit_in_every_scene(browser, explorer_url):
    ctx = browser.new_context(**PHONE)
    ctx.add_init_script(script=PAINT_PROBE_JS)
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene={SCENES[0].slug}")
        seen = 0
        for i, spec in enumerate(SCENES):
            open_scene(page, i)
            page.wait_for_timeout(1500)  # MathJax typesets the prose
            width = page.evaluate("() => document.documentElement.scrollWidth")
            assert width <= 390, (spec.slug, width)
            info = page.evaluate(WIDE_MATH_JS)
            assert not info["wide"], (spec.slug, info["wide"])
            seen += info["seen"]
            assert_text_inside_canvases(page, spec.slug)
        assert seen > 10  # typeset equations were found and measured
        # the displayed equations of the homogeneous prose (ξ_F (5.13)–(5.14), one per case,
        # once wider than the screen): each box ends on screen; a wider one scrolls inside it
        open_scene(page, [s.slug for s in SCENES].index("homogeneous"))
        page.wait_for_timeout(1500)
        boxes = page.evaluate(
            """() => { const out = []; const walk = (root) => {
                 for (const el of root.querySelectorAll('mjx-container[display="true"]')) {
                   out.push([el.scrollWidth, el.clientWidth, el.getBoundingClientRect().right]); }
                 for (const el of root.querySelectorAll('*')) if (el.shadowRoot) walk(el.shadowRoot);
               }; walk(document); return out; }"""
        )
        assert len(boxes) >= 4, boxes  # the scene's displayed equations were measured
        assert all(b[2] <= 390.5 for b in boxes), boxes
    finally:
        ctx.close()


#: JavaScript: the first 40 characters of every text painted on a shown canvas.
PAINTED_TEXTS_JS = """() => {
  const out = [];
  for (const c of window.__paintProbe.all) {
    const r = c.getBoundingClientRect();
    if (!c.isConnected || r.width < 50 || r.height < 50) continue;
    for (const it of window.__paintProbe.rec.get(c)) {
      if (it.kind.startsWith('text ')) out.push(it.kind.slice(5));
    }
  }
  return out;
}"""


@pytest.mark.parametrize("slug", ["homogeneous", "graded", "breaking"])
def test_phone_station_texts_fit_at_Dr_above_0(browser, explorer_url, slug):
    """The station figure's L1 distance (D_r > 0) is painted on a phone, inside its canvas."""
    ctx = browser.new_context(**PHONE)
    ctx.add_init_script(script=PAINT_PROBE_JS)
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene={slug}&Dr=0.004")
        page.wait_for_timeout(1500)
        assert_text_inside_canvases(page, slug)
        texts = page.evaluate(PAINTED_TEXTS_JS)
        assert any(t.startswith("L1 = ") for t in texts), texts  # the distance was drawn
    finally:
        ctx.close()


#: Init script: count the searches of the page's whole view index (``Bokeh.index.find``).
COUNT_FINDS_JS = """() => {
  const find = Bokeh.index.find.bind(Bokeh.index);
  window.__finds = 0;
  Bokeh.index.find = function* (model) { window.__finds += 1; yield* find(model); };
}"""


def test_text_fitting_after_a_resize_keeps_its_views_and_still_fits(browser, explorer_url):
    """A resize refits every title and label: within the canvas, without a page-wide search.

    The fitting runs on every change of a frame's size (a slider step that widens a tick
    label too).  Walking every view of the page for each text cost 0.5 ms a search on the
    cone's page, 60 searches a step; the figure's view is kept and its texts' views are
    its own renderer views.
    """
    ctx = browser.new_context(viewport={"width": 1366, "height": 768})
    ctx.add_init_script(script=PAINT_PROBE_JS)
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene=homogeneous&projector=true")
        wait_for_plots(page, 90000)
        assert_text_inside_canvases(page, "homogeneous")
        page.evaluate(COUNT_FINDS_JS)
        page.set_viewport_size({"width": 1000, "height": 768})  # every frame narrower
        page.wait_for_timeout(1500)
        assert_text_inside_canvases(page, "homogeneous")
        assert page.evaluate("window.__finds") == 0
    finally:
        ctx.close()
