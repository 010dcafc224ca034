"""The browser side of the explorer's page: projector class and lecture arrow keys.

The explorer (Gajjar & Gray 2014, *J. Fluid Mech.* 757; Gajjar *et al.* 2016,
*J. Fluid Mech.* 794) is drawn by Panel inside shadow roots; two things need the document
itself, and :class:`PageBridge` (an invisible ``JSComponent``) does them:

- projector mode: it sets the class :data:`app.theme_css.PROJECTOR_CLASS` on ``<html>``
  while ``projector`` is true (the page CSS of :mod:`app.theme_css` keys on it);
- the BokehJS paint fixes of :data:`app.tuning.PAINT_FIX_JS` (``paint_fix``), run when the
  bridge renders, at page load: Bokeh's ``DocumentReady`` waits for every view, and a figure
  in a collapsed card never finishes;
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

from .theme_css import PROJECTOR_CLASS
from .tuning import PAINT_FIX_JS

__all__ = ["PageBridge", "KEY_STEPS"]

#: Keys that step the lecture, and by how much.
KEY_STEPS = {"ArrowRight": 1, "ArrowLeft": -1, "PageDown": 1, "PageUp": -1}

_ESM = """
const STEPS = %(steps)s;
const CLASS = %(cls)s;

function typing(e) {
  const t = (e.composedPath && e.composedPath()[0]) || e.target;
  if (!t || !t.tagName) return false;
  const tag = t.tagName.toUpperCase();
  if (tag === "INPUT" || tag === "TEXTAREA" || tag === "SELECT") return true;
  if (t.isContentEditable) return true;
  const role = t.getAttribute && t.getAttribute("role");
  return role === "slider" || role === "spinbutton" || role === "textbox" || role === "listbox";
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
  model.on("remove", () => {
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

    _esm = _ESM % {
        "steps": repr(KEY_STEPS).replace("'", '"'),
        "cls": repr(PROJECTOR_CLASS).replace("'", '"'),
        "paint_fix": PAINT_FIX_JS,
    }

    def __init__(self, **params: Any) -> None:
        params.setdefault("width", 0)
        params.setdefault("height", 0)
        params.setdefault("margin", 0)
        super().__init__(**params)
        self._on_step: list[Callable[[int], None]] = []

    def on_step(self, callback: Callable[[int], None]) -> None:
        """Call ``callback(+1 | -1)`` when a lecture key is pressed in the browser."""
        self._on_step.append(callback)

    def _handle_msg(self, data: Any) -> None:
        """A key message from the browser; anything but ``{"step": ±1}`` is ignored."""
        if not isinstance(data, dict):
            return
        step = data.get("step")
        if isinstance(step, bool) or step not in (1, -1):
            return
        for cb in self._on_step:
            cb(int(step))
