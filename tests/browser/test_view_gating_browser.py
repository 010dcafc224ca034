"""In a real browser, a figure below the window is not redrawn until it is scrolled to.

The homogeneous scene at 1400 × 1000: the parameter diagram and fig. 9 are in the window, the
physical (x, z) figure is below it.  An arrow-key step of γ must redraw the first and leave
the (x, z) figure as it was; scrolling down must then draw it, with the data that a page
tall enough to show every figure draws for the same step (the same history: the drawn ξ
window depends on it).  No error is logged.
"""

from __future__ import annotations

from typing import Any

import pytest

from .conftest import PAGE_LOAD_MS, wait_for_bokeh

pytestmark = pytest.mark.browser

#: JavaScript: {figure title: checksum of the data of its glyphs' sources}.
FIGURE_DATA_JS = """() => {
  const sum = (v) => {
    let s = 0, n = 0;
    const add = (x) => { if (typeof x === 'number' && isFinite(x)) { s += x * (1 + (n % 7)); n++; } };
    for (const x of v) { if (ArrayBuffer.isView(x) || Array.isArray(x)) for (const y of x) add(y); else add(x); }
    return [n, Math.round(s * 1e6) / 1e6];
  };
  const out = {};
  for (const doc of window.Bokeh.documents) {
    for (const m of doc._all_models.values()) {
      if (m.type !== 'Figure' || !m.title || !m.title.text) continue;
      const parts = [];
      for (const r of m.renderers) {
        const d = r.data_source && r.data_source.data;
        if (!d) continue;
        for (const k of Object.keys(d).sort()) parts.push([k, sum(d[k])]);
      }
      out[m.title.text] = JSON.stringify(parts);
    }
  }
  return out;
}"""

#: JavaScript: scroll the template's main column to the bottom.
SCROLL_DOWN_JS = """() => { const m = document.querySelector('#main'); m.scrollTop = m.scrollHeight; return m.scrollTop; }"""


def _open(page: Any, url: str, height: int = 1000) -> list[str]:
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"pageerror: {e}"))
    page.set_viewport_size({"width": 1400, "height": height})
    page.goto(url, wait_until="load", timeout=PAGE_LOAD_MS)
    wait_for_bokeh(page, 60_000)
    page.wait_for_timeout(2500)
    return errors


def _title(data: dict[str, str], part: str) -> str:
    (t,) = [k for k in data if part in k]
    return t


def _tall_page_after_a_step(browser: Any, url: str) -> dict[str, str]:
    """The oracle: the figures' data of a page tall enough to show every figure at once,
    after the same γ step (0.9 → 0.895)."""
    other = browser.new_page()
    try:
        _open(other, url, height=4000)
        other.locator(".noUi-handle").first.press("ArrowLeft")
        other.wait_for_function("() => window.location.search.includes('gamma=0.895')")
        other.wait_for_timeout(1500)
        return other.evaluate(FIGURE_DATA_JS)
    finally:
        other.close()


def test_a_figure_below_the_window_is_drawn_when_scrolled_to(page, explorer_url, browser):
    url = f"{explorer_url}?scene=homogeneous&gamma=0.9&phi0=0.5"
    errors = _open(page, url)
    before = page.evaluate(FIGURE_DATA_JS)
    xz, xiF = _title(before, "Physical"), _title(before, "Complete-segregation")
    page.locator(".noUi-handle").first.press("ArrowLeft")  # γ: 0.9 → 0.895 (a step of 0.005)
    page.wait_for_function("() => window.location.search.includes('gamma=0.895')")
    page.wait_for_timeout(1500)
    stepped = page.evaluate(FIGURE_DATA_JS)
    assert stepped[xiF] != before[xiF]  # in view: redrawn
    assert stepped[xz] == before[xz]  # below the window: its last picture
    page.evaluate(SCROLL_DOWN_JS)
    page.wait_for_timeout(2500)
    scrolled = page.evaluate(FIGURE_DATA_JS)
    assert scrolled[xz] != before[xz]
    # the oracle: a page showing every figure at once, through the same step
    tall = _tall_page_after_a_step(browser, url)
    assert tall[xz] != before[xz]
    assert scrolled[xz] == tall[xz]
    assert scrolled[xiF] == tall[xiF]
    assert not errors, errors


#: Before the page's scripts: an ``IntersectionObserver`` that watches but never reports (as
#: on a busy page whose first observer callbacks come frames late).
SILENT_OBSERVER_JS = """
window.IntersectionObserver = class {
  constructor(cb, opts) { this.cb = cb; }
  observe(el) {}
  unobserve(el) {}
  disconnect() {}
  takeRecords() { return []; }
};
"""


def test_a_figure_not_yet_measured_counts_as_in_view(page, explorer_url, browser):
    """Until the observer has measured a figure, the page reports it as in view.

    With the observer silent, every figure is unmeasured: a γ step must redraw all of them,
    the (x, z) figure below the window too, exactly as on a page tall enough to show them.
    """
    page.add_init_script(SILENT_OBSERVER_JS)
    url = f"{explorer_url}?scene=homogeneous&gamma=0.9&phi0=0.5"
    errors = _open(page, url)
    before = page.evaluate(FIGURE_DATA_JS)
    xz, xiF = _title(before, "Physical"), _title(before, "Complete-segregation")
    page.locator(".noUi-handle").first.press("ArrowLeft")  # γ: 0.9 → 0.895
    page.wait_for_function("() => window.location.search.includes('gamma=0.895')")
    page.wait_for_timeout(1500)
    stepped = page.evaluate(FIGURE_DATA_JS)
    tall = _tall_page_after_a_step(browser, url)
    for title in (xz, xiF):
        assert stepped[title] != before[title], title
        assert stepped[title] == tall[title], title
    assert not errors, errors
