"""Version-specific tuning of Panel and BokehJS, in one place, behind a version check.

Everything here changes *how fast* the explorer draws, never *what* it draws:

- :data:`PAINT_FIX_JS`: four BokehJS prototype patches (private BokehJS internals), run in
  the browser by :func:`install_paint_fix`;
- :class:`PromptFloatSlider` / :class:`LiveSlider`: sliders without Panel's 20 ms debounce,
  whose browser change is answered in one message (Panel's private ``_debounce`` and
  ``_slider_widget`` class attributes, and its ``_process_events`` in one hold);
- :func:`pack_lines` / :data:`UNPACK_JS`: the wire format of the feature lines (all lines of a
  figure in one float32 array, unpacked in the browser by a public ``CustomJSTransform``);
- :data:`FIT_TEXT_JS`: the one part that changes what is drawn, not how fast: a title or axis
  label longer than its figure's canvas is drawn smaller (:func:`app.figures.fit_text`); it
  measures the texts with BokehJS's own (private) text boxes, so on other versions the
  texts keep their size and may be clipped.

The private parts are applied only on the versions they were written and tested for
(:data:`TESTED`); on any other version they are skipped with one log line, and the explorer
runs on the plain public API.  ``SEGCORE_EXPLORER_PAINT_FIX=0`` switches the BokehJS patches
off on purpose; ``tests/browser/test_live_repaint.py`` checks that both paths draw the same
pixels.
"""

from __future__ import annotations

import logging
import os
from importlib.metadata import PackageNotFoundError, version
from typing import Any, TypeVar

import numpy as np
import panel as pn

__all__ = [
    "TESTED",
    "tuning_applies",
    "PAINT_FIX_JS",
    "install_paint_fix",
    "paint_fix_enabled",
    "PromptFloatSlider",
    "PromptIntSlider",
    "LiveSlider",
    "UNPACK_JS",
    "pack_lines",
    "FIT_TEXT_JS",
]

log = logging.getLogger(__name__)

_S = TypeVar("_S", bound=pn.widgets.Widget)

#: Versions the private tuning was written and tested for: ``[low, high)`` per package.
#: Keep in step with the upper bounds of the ``app`` extra in pyproject.toml.
TESTED: dict[str, tuple[tuple[int, int], tuple[int, int]]] = {
    "bokeh": ((3, 4), (3, 11)),
    "panel": ((1, 5), (1, 12)),
}

_reported: set[str] = set()


def _major_minor(package: str) -> tuple[int, int] | None:
    try:
        parts = version(package).split(".")
        return int(parts[0]), int("".join(c for c in parts[1] if c.isdigit()) or 0)
    except (PackageNotFoundError, ValueError, IndexError):
        return None


def tuning_applies(package: str) -> bool:
    """True if ``package``'s installed version is one the tuning was tested on.

    Logs once per package when it is not (the tuning is then skipped).
    """
    low, high = TESTED[package]
    got = _major_minor(package)
    ok = got is not None and low <= got < high
    if not ok and package not in _reported:
        _reported.add(package)
        log.warning(
            "%s %s is outside the tested range [%d.%d, %d.%d): its tuning is skipped",
            package, version(package) if got else "?", *low, *high,
        )  # fmt: skip
    return ok


#: Four harmless BokehJS fixes, installed per document by :func:`install_paint_fix`:
#:
#: 1. BokehJS rewrites every renderer's position stylesheet on every paint, even when the
#:    text is unchanged; the browser then invalidates the styles of the whole figure and
#:    each later ``getComputedStyle`` of the paint forces a style recalculation.  Identical
#:    rewrites are skipped.
#: 2. Every repaint (and every paint after a data change) first re-measures the figure's side
#:    panels (axes with their tick labels, title, colour bar) to see whether the layout must
#:    change.  When only overlay-level renderers asked for the paint (a slider step: see
#:    :func:`live`), no side panel can have changed size: a range, axis, title or legend
#:    change invalidates every painter or requests a layout, and then the full check runs as
#:    before.  The check is skipped only in that case.
#: 3. Every visual property (line colour, width, …) is first looked up as a CSS variable
#:    (``--bk-line-color`` …) with ``getComputedStyle`` on each paint, which forces a style
#:    recalculation whenever a renderer's position stylesheet moved in the same paint.  No
#:    stylesheet of Panel, Bokeh or the explorer defines these variables, so the lookup
#:    returns "" (unset) at once and the model's values are used, as they were.
#:
#: 4. Every paint of a glyph renderer also moves the renderer's own DOM element to the
#:    glyph's data bounds (``RendererView.update_position``), so after a data change each
#:    renderer's position stylesheet holds new numbers.  That element is empty (the glyphs
#:    are drawn on the canvas; it holds only stylesheets and takes no pointer events), but
#:    each rewrite invalidates the figure's styles, and the next measurement of the paint
#:    (a legend's ``getBoundingClientRect``) forces a style and layout pass: three per
#:    step of the flux scene, one per figure, where one is needed.  While the element holds
#:    nothing but stylesheets it stays where its first paint put it.
#:
#: None changes anything on screen: tests/browser/test_live_repaint.py compares the figures
#: pixel by pixel with and without them (``SEGCORE_EXPLORER_PAINT_FIX=0``).
PAINT_FIX_JS = """
const dom = (window.Bokeh && Bokeh.require) ? Bokeh.require("core/dom") : null;
const proto = dom && dom.InlineStyleSheet ? dom.InlineStyleSheet.prototype : null;
if (proto && proto._update && !proto._segcore_same_css) {
  const update = proto._update;
  proto._update = function (css) { if (this.el.textContent !== css) update.call(this, css); };
  proto._segcore_same_css = true;
}
const canvas = (window.Bokeh && Bokeh.require) ? Bokeh.require("models/plots/plot_canvas") : null;
const plot = canvas && canvas.PlotView ? canvas.PlotView.prototype : null;
if (plot && plot._invalidate_layout_if_needed && !plot._segcore_overlay_check) {
  const check = plot._invalidate_layout_if_needed;
  plot._invalidate_layout_if_needed = function () {
    const painters = this._invalidated_painters;
    if (!this._needs_layout && this._invalidate_all === false && painters && painters.size > 0) {
      let overlay = true;
      for (const p of painters) if (p.model.level !== "overlay") { overlay = false; break; }
      if (overlay) return;  // only overlay renderers changed: no side panel moved
    }
    check.call(this);
  };
  plot._segcore_overlay_check = true;
}
const visual = (window.Bokeh && Bokeh.require) ? Bokeh.require("core/visuals/visual") : null;
const vp = visual && visual.VisualProperties ? visual.VisualProperties.prototype : null;
if (vp && vp._get_css_value && !vp._segcore_no_css_values) {
  vp._get_css_value = function () { return ""; };  // no stylesheet defines --bk-line-* etc.
  vp._segcore_no_css_values = true;
}
const glyph = (window.Bokeh && Bokeh.require) ? Bokeh.require("models/renderers/glyph_renderer") : null;
const gv = glyph && glyph.GlyphRendererView ? glyph.GlyphRendererView.prototype : null;
if (gv && gv.update_position && !gv._segcore_still_element) {
  const place = gv.update_position;
  const empty = (root) => {
    for (const el of root.children) if (el.tagName !== "STYLE" && el.tagName !== "LINK") return false;
    return true;
  };
  gv.update_position = function () {
    const root = this.shadow_el;
    if (this._segcore_placed && root != null && empty(root)) return;  // nothing in it to move
    place.call(this);
    this._segcore_placed = true;
  };
  gv._segcore_still_element = true;
}
"""


def paint_fix_enabled() -> bool:
    """Whether the page runs :data:`PAINT_FIX_JS`: not when ``SEGCORE_EXPLORER_PAINT_FIX=0``
    (A/B measurements and the pixel comparison test), and not on a Bokeh version outside
    :data:`TESTED` (logged once)."""
    if os.environ.get("SEGCORE_EXPLORER_PAINT_FIX", "1") == "0":
        return False
    return tuning_applies("bokeh")


def install_paint_fix(doc: Any) -> bool:
    """Run :data:`PAINT_FIX_JS` in the browser once ``doc`` is ready; whether it will.

    Bokeh's ``DocumentReady`` waits until every view of the page has finished rendering; a
    figure in a collapsed card never does (the cone scene has several), so the explorer's
    page also runs the fixes as soon as its :class:`~app.page.PageBridge` renders
    (``paint_fix``).  The code guards itself, so whichever comes first installs it once.
    """
    from bokeh.events import DocumentReady
    from bokeh.models import CustomJS

    if doc is None or not paint_fix_enabled():
        return False
    doc.js_on_event(DocumentReady, CustomJS(code=PAINT_FIX_JS))
    return True


def _prompt_slider(base: type[_S] = pn.widgets.FloatSlider) -> type[_S]:  # type: ignore[assignment]
    """``base`` (a Panel slider) whose browser changes reach Python on the next event-loop turn.

    Panel debounces every browser change by ``_debounce`` ms (20 in Panel 1.11, 50 in 1.9)
    before the watchers run; on a slider step that wait is a third of the whole redraw.
    Changes arriving while an update runs are still merged into one (Panel collects them
    until the pending callback has run), so a fast drag does not queue.

    Panel's processing of the change (the private ``Syncable._process_events``) runs in one
    ``pn.io.hold()``: an editable slider's text box, which Panel sets to the new value
    before the scene's watcher runs, would otherwise leave in a message of its own, built,
    sent and applied in the browser before the figures' message (an A/B of 128 steps each,
    homogeneous γ and S_r, graded γ and ψ_A: p95 −6 and −18 ms, first change −1 and
    −3 ms).  ``tests/browser/test_one_message.py`` checks the single message.

    No public way: the wait is the class attribute ``Syncable._debounce``
    (``panel/reactive.py``: ``_debounce = 20``, used as
    ``doc.add_timeout_callback(cb, self._debounce)`` in ``_server_change``); no Panel widget
    overrides it, no widget parameter or ``pn.config`` setting sets it (``pn.config.throttled``
    only waits for the mouse release), and ``value_throttled`` goes through the same wait.
    Outside :data:`TESTED` (Panel) ``base`` itself is returned.
    """
    if not tuning_applies("panel"):
        return base
    doc = f"``{base.__name__}`` without Panel's debounce (:func:`_prompt_slider`)."

    def _process_events(self: Any, events: dict[str, Any]) -> None:
        # one hold around Panel's processing of the browser's change: what the watchers set
        # (an editable slider's text box, the scene's figures) leaves in ONE message
        with pn.io.hold():
            base._process_events(self, events)  # type: ignore[attr-defined]

    attrs = {"_debounce": 0, "_process_events": _process_events, "__doc__": doc,
             "__module__": __name__}  # fmt: skip
    return type(f"Prompt{base.__name__}", (base,), attrs)


#: The explorer's float slider (Panel's own ``FloatSlider`` outside :data:`TESTED`).
PromptFloatSlider = _prompt_slider()
#: The explorer's integer slider ("characteristics drawn"; Panel's own outside :data:`TESTED`).
PromptIntSlider = _prompt_slider(pn.widgets.IntSlider)


def _live_slider() -> type[pn.widgets.EditableFloatSlider]:
    if PromptFloatSlider is pn.widgets.FloatSlider:
        return pn.widgets.EditableFloatSlider

    class LiveSlider(pn.widgets.EditableFloatSlider):
        """``EditableFloatSlider`` (slider + text box) built on :class:`PromptFloatSlider`.

        No public way: ``EditableFloatSlider`` makes its slider from the class attribute
        ``_slider_widget`` (``panel/widgets/slider.py``, ``_EditableContinuousSlider``).  A
        ``pn.viewable.Viewer`` of a public ``FloatSlider`` and ``FloatInput`` would still wait
        the 20 ms (:class:`PromptFloatSlider`), and would re-implement what Panel's composite
        does (the text box widening the slider's range in the browser, ``fixed_start``/
        ``fixed_end``, ``editable``, the label and the two-way syncing of ``value`` and
        ``value_throttled``).
        """

        _slider_widget = PromptFloatSlider

    return LiveSlider


#: The explorer's editable slider (Panel's own ``EditableFloatSlider`` outside :data:`TESTED`).
LiveSlider = _live_slider()


#: BokehJS side of :func:`pack_lines`: row i of the multi-line is ``P[start[i]:stop[i]]`` for x
#: (``axis`` 0) and ``P[n + start[i]:n + stop[i]]`` for y (``axis`` 1), where ``P = xs[0]``
#: holds every x, then every y, and ``n = stop[-1]``.
UNPACK_JS = """
const start = src.get_column("start"), stop = src.get_column("stop");
const P0 = src.get_column("xs")[0] ?? [];
const off = stop.length > 0 ? axis * stop[stop.length - 1] : 0;
// a plain typed-array view: BokehJS's NDArray subclasses do not construct sub-views
const P = P0 instanceof Float32Array ? new Float32Array(P0.buffer, P0.byteOffset, P0.length)
  : ArrayBuffer.isView(P0) ? new Float64Array(P0.buffer, P0.byteOffset, P0.length) : P0;
const out = new Array(start.length);
for (let i = 0; i < out.length; i++) {
  const a = start[i] + off, b = stop[i] + off;
  out[i] = ArrayBuffer.isView(P) ? P.subarray(a, b) : Array.prototype.slice.call(P, a, b);
}
return out;
"""


def pack_lines(cols: dict[str, list[Any]]) -> dict[str, list[Any]]:
    """Pack the per-row lines of ``xs``/``ys`` into ONE float32 array in row 0 of ``xs``.

    Bokeh sends every array as its own websocket frame; a figure with five kinds of lines was
    ten frames per update, now one: row 0 of ``xs`` holds every row's x, then every row's y
    (float32: a ten-millionth of the axis span, far below a pixel; the float64 lines stay
    in Python for the CSV), the other rows of ``xs`` and all rows of ``ys`` are empty, and
    ``start``/``stop`` give each row's part (unpacked in the browser by :data:`UNPACK_JS`,
    in Python by ``lines_by_kind``).
    """
    xs, ys = cols["xs"], cols["ys"]
    sizes = [len(a) for a in xs]
    stops = np.cumsum(sizes).tolist() if sizes else []
    cols["start"] = [int(b - n) for b, n in zip(stops, sizes, strict=True)]
    cols["stop"] = [int(b) for b in stops]
    if xs:
        packed = np.concatenate([np.asarray(a, dtype=np.float32) for a in (*xs, *ys)])
        cols["xs"] = [packed] + [[] for _ in xs[1:]]
        cols["ys"] = [[] for _ in ys]
    return cols


#: JavaScript of :func:`app.figures.fit_text` (BokehJS internals: text views' ``graphics()``,
#: ``has_finished()``, ``Bokeh.index``): each title and axis label of ``fig`` at the size the
#: server asked for (its ``tags[0]``, pt), or the largest smaller size (in 0.2 pt steps,
#: at least 40 %) at which it stays inside the figure's canvas, measured by BokehJS's own
#: text boxes (plain and typeset alike) at each candidate size.  MathJax typesets
#: asynchronously: until every text view has finished it tries again.
FIT_TEXT_JS = """
const t0 = Date.now();
let passes = 0, stable = 0;
const pt = (s) => { const v = parseFloat(s); return String(s).endsWith('px') ? 0.75 * v : v; };
// not laid out or typeset yet: look again for up to two minutes (a busy machine)
const later = () => { if (Date.now() - t0 < 120000) setTimeout(run, 250); };
// the figure's view on the page (a tab shown again may leave an old, detached one behind)
// and the views of its texts under it.  A search of ``Bokeh.index`` walks every view of
// the page (0.5 ms on the cone's); the figure's view is kept once found (while attached)
// and a text's view is asked of the figure's own renderer views first
const cache = (window.__segcore_fit_view ??= new WeakMap());
const search = (model, pv) => {
  const views = [...Bokeh.index.find(model)];
  return pv == null
    ? views.find((v) => v.el != null && v.el.isConnected) ?? null
    : views.find((v) => v.plot_view === pv || v.parent === pv) ?? null;
};
const view_of = (model, pv) => {
  if (pv == null) {
    const kept = cache.get(model);
    if (kept != null && kept.el != null && kept.el.isConnected) return kept;
    const found = search(model, null);
    if (found != null) cache.set(model, found);
    return found;
  }
  const own = pv.renderer_views instanceof Map ? pv.renderer_views.get(model) : undefined;
  return own ?? search(model, pv);
};
const run = () => {
  const pv = view_of(fig, null);
  if (pv == null || pv.frame == null || pv.bbox == null) return later();
  const W = pv.bbox.width, H = pv.bbox.height, frame = pv.frame.bbox;
  if (!(W > 0 && H > 0)) return later();
  let pending = false, changed = false;
  const fit = (...args) => {
    try { fit1(...args); } catch (e) { console.warn('fit_text', e); }  // one text, not all
  };
  const fit1 = (model, prop, box, visuals, room) => {
    const want = model.tags && model.tags.length ? Number(model.tags[0]) : NaN;
    if (!(want > 0) || box == null || !(room > 0)) return;
    if (!box.has_finished()) { pending = true; return; }
    const g = box.graphics();
    const width_at = (size) => {
      g.visuals = { ...visuals.values(), font_size: size.toFixed(1) + 'pt' };
      g.angle = 0;
      return g.size().width;
    };
    let size = want;
    const full = width_at(want);
    if (full > room) {
      // text widths follow the font's x-height, which the browser rounds to whole pixels:
      // start from the proportional size and step down until it really fits
      size = Math.floor((10 * want * room) / full) / 10;
      while (size > 0.4 * want && width_at(size) > room) size -= 0.2;
      size = Math.max(size, 0.4 * want);
    }
    g.visuals = visuals.values();
    if (Math.abs(size - pt(model[prop])) > 0.05) {
      model[prop] = size.toFixed(1) + 'pt';
      changed = true;
    }
  };
  const titles = [fig.title, ...fig.above, ...fig.below];
  for (const t of titles.filter((m) => m != null && m.type === 'Title')) {
    const tv = view_of(t, pv);
    if (tv == null || tv.layout == null) continue;
    const left = tv.layout.bbox.left + (t.offset || 0);
    fit(t, 'text_font_size', tv._text_view, tv.visuals.text, W - left - 6);
  }
  for (const a of [...fig.left, ...fig.right, ...fig.below, ...fig.above]) {
    if (a == null || !('axis_label_text_font_size' in a)) continue;
    const av = view_of(a, pv);
    if (av == null || av.visuals == null) continue;
    const vertical = fig.left.includes(a) || fig.right.includes(a);
    const c = vertical ? frame.vcenter : frame.hcenter, n = vertical ? H : W;
    fit(a, 'axis_label_text_font_size', av._axis_label_view, av.visuals.axis_label_text,
        2 * Math.min(c, n - c) - 6);
  }
  // a smaller text moves the frame and changes the others' room: measure again until
  // three passes in a row change nothing (the layout has settled)
  if (pending) return later();
  stable = changed ? 0 : stable + 1;
  if (stable < 3 && ++passes < 60) setTimeout(run, 150);
};
if (cb_obj === fig) {
  run();
} else {
  // a font size changed: the server set it back to the asked size (projector mode on or
  // off): fit again, once the change is drawn; the sizes fitted here are smaller
  const prop = cb_obj.type === 'Title' ? 'text_font_size' : 'axis_label_text_font_size';
  const want = cb_obj.tags && cb_obj.tags.length ? Number(cb_obj.tags[0]) : NaN;
  if (pt(cb_obj[prop]) >= want - 0.05) setTimeout(run, 50);
}
"""
