"""The browser side of the explorer's page: projector class and lecture arrow keys.

The explorer (Gajjar & Gray 2014, *J. Fluid Mech.* 757; Gajjar *et al.* 2016,
*J. Fluid Mech.* 794) is drawn by Panel inside shadow roots; two things need the document
itself, and :class:`PageBridge` (an invisible ``JSComponent``) does them:

- projector mode: it sets the class :data:`app.theme_css.PROJECTOR_CLASS` on ``<html>``
  while ``projector`` is true (the page CSS of :mod:`app.theme_css` keys on it);
- the BokehJS paint fixes of :data:`app.tuning.PAINT_FIX_JS` (``paint_fix``), run when the
  bridge renders, at page load: Bokeh's ``DocumentReady`` waits for every view, and a figure
  in a collapsed card never finishes;
- figures in view: it watches the figures named by ``figures`` (Bokeh model ids) with an
  ``IntersectionObserver`` and reports which of them meet the window (within
  :data:`VIEW_MARGIN_PX`) as ``{"in_view": [id, ...]}`` whenever that set changes, so that
  a scene draws only what can be seen (:meth:`app.scenes.base.Scene.set_in_view`); a
  figure that has no view yet (inside a collapsed card), or whose view the observer has not
  measured yet, counts as in view until it is measured;
- exports: a PNG or SVG asked for by the export bar (``export_request``, set by
  :meth:`app.export.ExportBar.export` once the figures are up to date) is painted and
  downloaded here (:data:`app.export.EXPORT_JS`);
- lecture keys: while ``keys`` is true, ← and → (and Page Up / Page Down, what a
  presenter's remote sends) are reported to Python as ``{"step": -1 | 1}`` messages, unless
  the focus is in a text box, a select, a slider or an editable element (there the arrow
  keys belong to the widget).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import panel as pn
import param

from .export import EXPORT_JS
from .theme_css import PROJECTOR_CLASS
from .tuning import PAINT_FIX_JS

__all__ = ["PageBridge", "KEY_STEPS", "VIEW_MARGIN_PX", "MAX_WATCHED"]

#: Keys that step the lecture, and by how much.
KEY_STEPS = {"ArrowRight": 1, "ArrowLeft": -1, "PageDown": 1, "PageUp": -1}

#: A figure counts as in view this many pixels before it enters the window (above and
#: below), so that a figure scrolled into view is usually redrawn before it is seen.
VIEW_MARGIN_PX = 120

#: At most this many figures are watched, and an ``in_view`` report longer than this, or
#: with an id longer than 64 characters, is ignored (a message is bounded whatever it holds).
MAX_WATCHED = 64

_ESM = """
const STEPS = %(steps)s;
const CLASS = %(cls)s;
const MARGIN = %(margin)d;
const MAX_WATCHED = %(max_watched)d;

function typing(e) {
  const t = (e.composedPath && e.composedPath()[0]) || e.target;
  if (!t || !t.tagName) return false;
  const tag = t.tagName.toUpperCase();
  if (tag === "INPUT" || tag === "TEXTAREA" || tag === "SELECT") return true;
  if (t.isContentEditable) return true;
  const role = t.getAttribute && t.getAttribute("role");
  return role === "slider" || role === "spinbutton" || role === "textbox" || role === "listbox";
}

// the watched figures that meet the window; reported when the set changes.  A figure with
// no view yet (in a collapsed card, on a busy page) counts as in view until it has one, and
// so does a figure whose view the observer has not yet measured (its first callback can
// come frames later, or only with the next frame the page paints).
function watch_view(model) {
  let observer = null, shown = new Set(), pending = new Set(), unmeasured = new Set();
  let timer = null, sent = null, tries = 0, generation = 0;
  const report = () => {
    timer = null;
    const ids = [...new Set([...shown, ...pending, ...unmeasured])].sort();
    const key = ids.join(",");
    if (key !== sent) { sent = key; model.send_msg({ in_view: ids }); }
  };
  const later = () => { if (timer === null) timer = setTimeout(report, 20); };
  const attach = (gen) => {
    if (gen !== generation) return;
    for (const id of [...pending]) {
      const view = window.Bokeh && Bokeh.index ? Bokeh.index.find_one_by_id(id) : null;
      if (view && view.el) {
        view.el.dataset.segcoreFigure = id;
        pending.delete(id);
        unmeasured.add(id);
        observer.observe(view.el);  // its first callback says whether it is in view
      }
    }
    if (pending.size) setTimeout(() => attach(gen), tries++ < 50 ? 200 : 2000);
  };
  const start = () => {
    if (observer) observer.disconnect();
    generation += 1;
    shown = new Set(); unmeasured = new Set(); sent = null; tries = 0;
    const ids = (model.figures || []).slice(0, MAX_WATCHED);
    pending = new Set(ids);
    if (!ids.length || !window.IntersectionObserver) return;
    observer = new IntersectionObserver((entries) => {
      for (const e of entries) {
        const id = e.target.dataset.segcoreFigure;
        unmeasured.delete(id);
        if (e.isIntersecting) shown.add(id); else shown.delete(id);
      }
      later();
    }, { rootMargin: MARGIN + "px 0px " + MARGIN + "px 0px" });
    attach(generation);
    later();
  };
  model.on("figures", start);
  start();
  return () => { generation += 1; if (observer) observer.disconnect(); };
}

function export_figure(req) {
  if (!Array.isArray(req) || req.length < 3) return;
  const id = req[0], kind = req[1] === "svg" ? "svg" : "png", name = String(req[2]);
%(export)s
}

function paint_fix() {
%(paint_fix)s
}

export function render({ model }) {
  if (model.paint_fix) paint_fix();
  const apply = () => document.documentElement.classList.toggle(CLASS, !!model.projector);
  apply();
  model.on("projector", apply);
  const onkey = (e) => {
    if (!model.keys || e.defaultPrevented || e.altKey || e.ctrlKey || e.metaKey) return;
    const step = STEPS[e.key];
    if (step === undefined || typing(e)) return;
    e.preventDefault();
    model.send_msg({ step: step });
  };
  document.addEventListener("keydown", onkey);
  const unwatch = watch_view(model);
  model.on("export_request", () => export_figure(model.export_request));
  model.on("remove", () => {
    unwatch();
    document.removeEventListener("keydown", onkey);
    document.documentElement.classList.remove(CLASS);
  });
  const el = document.createElement("span");
  el.className = "segcore-page-bridge";
  return el;
}
"""


class PageBridge(pn.custom.JSComponent):
    """An invisible component: projector class on ``<html>``, lecture arrow keys."""

    projector = param.Boolean(False, doc="Set the projector class on <html>.")
    keys = param.Boolean(False, doc="Report ←/→ key presses (lecture mode).")
    paint_fix = param.Boolean(False, constant=True, doc="Run the BokehJS paint fixes on render.")
    figures = param.List(default=[], item_type=str, doc="Ids of the figures to watch.")
    export_request = param.List(
        default=[], item_type=str, doc="[figure id, 'png' | 'svg', file name, serial]: download it."
    )

    _esm = _ESM % {
        "steps": repr(KEY_STEPS).replace("'", '"'),
        "cls": repr(PROJECTOR_CLASS).replace("'", '"'),
        "paint_fix": PAINT_FIX_JS,
        "export": EXPORT_JS,
        "margin": VIEW_MARGIN_PX,
        "max_watched": MAX_WATCHED,
    }

    def __init__(self, **params: Any) -> None:
        params.setdefault("width", 0)
        params.setdefault("height", 0)
        params.setdefault("margin", 0)
        super().__init__(**params)
        self._on_step: list[Callable[[int], None]] = []
        self._on_view: list[Callable[[frozenset[str]], None]] = []

    def on_step(self, callback: Callable[[int], None]) -> None:
        """Call ``callback(+1 | -1)`` when a lecture key is pressed in the browser."""
        self._on_step.append(callback)

    def on_view(self, callback: Callable[[frozenset[str]], None]) -> None:
        """Call ``callback(ids)`` with the watched figures in view whenever that set changes."""
        self._on_view.append(callback)

    def _handle_msg(self, data: Any) -> None:
        """A message from the browser: ``{"step": ±1}`` or ``{"in_view": [id, ...]}``.

        Anything else, and an ``in_view`` list that is not a short list of short strings
        naming watched figures, is ignored.
        """
        if not isinstance(data, dict):
            return
        if "in_view" in data:
            ids = data["in_view"]
            watched = set(self.figures)
            if (
                isinstance(ids, list)
                and len(ids) <= MAX_WATCHED
                and all(isinstance(i, str) and len(i) <= 64 for i in ids)
            ):
                shown = frozenset(i for i in ids if i in watched)
                for view_cb in self._on_view:
                    view_cb(shown)
            return
        step = data.get("step")
        if isinstance(step, bool) or step not in (1, -1):
            return
        for cb in self._on_step:
            cb(int(step))
