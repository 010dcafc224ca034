"""Real-browser check: an arrow-key step of an editable slider is answered by ONE message.

Panel's editable slider sets its text box to the slider's new value, and the scene redraws
its figures; both happen while Panel processes the browser's message.  The explorer's
sliders process it in one hold (``app/tuning.py``, ``_prompt_slider``), so the text box and
the figures leave the server in one ``PATCH-DOC`` message: the first message of the step
that changes anything carries the figures' new data, and no message with the text box
alone is sent (and waited for) before it.  The check records, in the page, every message
of the websocket (a wrapper installed before the page loads) around one step.  On the code
before the hold, the homogeneous scene's first message was the text box alone; the graded
scene's already carried both (it is checked too, so that it stays so).
"""

from __future__ import annotations

import json

import pytest

from .conftest import PAGE_LOAD_MS, wait_for_bokeh
from .page_helpers import ARROW_STEP_JS

pytestmark = pytest.mark.browser

#: Before the page's scripts: every websocket message the page receives, in order.
RECORD_JS = """(() => {
  const Orig = window.WebSocket;
  window.__frames = [];
  window.WebSocket = function (...args) {
    const ws = new Orig(...args);
    ws.addEventListener('message', (e) => {
      if (typeof e.data === 'string') window.__frames.push(e.data);
    });
    return ws;
  };
  window.WebSocket.prototype = Orig.prototype;
  Object.assign(window.WebSocket, Orig);
})();"""


def _patches(frames: list[str]) -> list[list[dict]]:
    """The events of each PATCH-DOC message (a header frame, then its content frame)."""
    out = []
    for i, f in enumerate(frames[:-1]):
        try:
            head = json.loads(f)
        except ValueError:
            continue
        if isinstance(head, dict) and head.get("msgtype") == "PATCH-DOC":
            # the next frames: metadata ("{}"), then the content with the events
            for g in frames[i + 1 : i + 3]:
                body = json.loads(g)
                if isinstance(body, dict) and "events" in body:
                    out.append(body["events"])
                    break
    return out


@pytest.mark.parametrize("query", ["scene=homogeneous", "scene=graded"])
def test_a_slider_step_sends_the_text_box_and_the_figures_together(page, explorer_url, query):
    page.add_init_script(RECORD_JS)
    page.set_viewport_size({"width": 1400, "height": 1000})
    page.goto(f"{explorer_url}?{query}", wait_until="load", timeout=PAGE_LOAD_MS)
    wait_for_bokeh(page)
    page.wait_for_timeout(3000)  # the first paints, deferred texts and the address settle
    for key in ("ArrowRight", "ArrowLeft"):
        page.evaluate("() => { window.__frames.length = 0; }")
        page.evaluate(ARROW_STEP_JS, [0, key])  # γ, the first handle
        # until the figures' data arrived (the deferred texts and the address come later)
        page.wait_for_function(
            "() => window.__frames.some((f) => f.includes('ColumnDataChanged')"
            " || f.includes('ColumnsPatched'))",
            timeout=30000,
        )
        first = _patches(page.evaluate("() => window.__frames"))[0]
        kinds = {e["kind"] for e in first}
        # the figures' new data …
        assert kinds & {"ColumnDataChanged", "ColumnsPatched"}, kinds
        # … and the text box's new value, in the same message
        assert any(e["kind"] == "ModelChanged" and e.get("attr") == "value" for e in first), first
        page.wait_for_timeout(600)


def test_a_slider_step_sends_nothing_to_another_visitor(page, explorer_url):
    """Two visitors of one server: a step on one page sends no message to the other (Panel's
    busy state is process-wide, so a header spinner on each page would be switched on and
    off by every visitor's steps: two messages to every page per step)."""
    other = page.context.browser.new_context().new_page()
    try:
        for p in (page, other):
            p.add_init_script(RECORD_JS)
            p.set_viewport_size({"width": 1400, "height": 1000})
            p.goto(f"{explorer_url}?scene=homogeneous", wait_until="load", timeout=PAGE_LOAD_MS)
            wait_for_bokeh(p)
        page.wait_for_timeout(3000)  # both pages' first paints, texts and addresses settle
        other.evaluate("() => { window.__frames.length = 0; }")
        for key in ("ArrowRight", "ArrowLeft"):
            page.evaluate("() => { window.__frames.length = 0; }")
            page.evaluate(ARROW_STEP_JS, [0, key])
            page.wait_for_function(
                "() => window.__frames.some((f) => f.includes('ColumnDataChanged'))",
                timeout=30000,
            )
            page.wait_for_timeout(800)  # the step's deferred texts and address too
        assert _patches(other.evaluate("() => window.__frames")) == []
    finally:
        other.context.close()
