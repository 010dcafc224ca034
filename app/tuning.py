"""Version-specific tuning of Panel and BokehJS, in one place, behind a version check.

Everything here changes *how fast* the explorer draws, never *what* it draws:

- :data:`PAINT_FIX_JS`: three BokehJS prototype patches (private BokehJS internals), run in
  the browser by :func:`install_paint_fix`;
- :class:`PromptFloatSlider` / :class:`LiveSlider`: sliders without Panel's 20 ms debounce
  (Panel's private ``_debounce`` and ``_slider_widget`` class attributes);
- :func:`pack_lines` / :data:`UNPACK_JS`: the wire format of the feature lines (all lines of a
  figure in one float32 array, unpacked in the browser by a public ``CustomJSTransform``).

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
from typing import Any

import numpy as np
import panel as pn

__all__ = [
    "TESTED",
    "tuning_applies",
    "PAINT_FIX_JS",
    "install_paint_fix",
    "PromptFloatSlider",
    "LiveSlider",
    "UNPACK_JS",
    "pack_lines",
]

log = logging.getLogger(__name__)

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


#: Three harmless BokehJS fixes, installed per document by :func:`install_paint_fix`:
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
"""


def install_paint_fix(doc: Any) -> bool:
    """Run :data:`PAINT_FIX_JS` in the browser once ``doc`` is ready.

    Returns whether it was installed: not without a document, not when
    ``SEGCORE_EXPLORER_PAINT_FIX=0`` (A/B measurements and the pixel comparison test), and
    not on a Bokeh version outside :data:`TESTED` (logged once).
    """
    from bokeh.events import DocumentReady
    from bokeh.models import CustomJS

    if os.environ.get("SEGCORE_EXPLORER_PAINT_FIX", "1") == "0" or doc is None:
        return False
    if not tuning_applies("bokeh"):
        return False
    doc.js_on_event(DocumentReady, CustomJS(code=PAINT_FIX_JS))
    return True


def _prompt_slider() -> type[pn.widgets.FloatSlider]:
    if not tuning_applies("panel"):
        return pn.widgets.FloatSlider

    class PromptFloatSlider(pn.widgets.FloatSlider):
        """A ``FloatSlider`` whose browser changes reach Python on the next event-loop turn.

        Panel debounces every browser change by ``_debounce`` ms (20 in Panel 1.11, 50 in
        1.9) before the watchers run; on a slider step that wait is a third of the whole
        redraw.  Changes arriving while an update runs are still merged into one (Panel
        collects them until the pending callback has run), so a fast drag does not queue.
        """

        _debounce = 0

    return PromptFloatSlider


#: The explorer's float slider (Panel's own ``FloatSlider`` outside :data:`TESTED`).
PromptFloatSlider = _prompt_slider()


def _live_slider() -> type[pn.widgets.EditableFloatSlider]:
    if PromptFloatSlider is pn.widgets.FloatSlider:
        return pn.widgets.EditableFloatSlider

    class LiveSlider(pn.widgets.EditableFloatSlider):
        """``EditableFloatSlider`` (slider + text box) built on :class:`PromptFloatSlider`."""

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
