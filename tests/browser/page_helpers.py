"""Helpers of the page-layout browser tests (layout, export, lecture).

Geometry is read with ``getBoundingClientRect`` through Playwright's CSS locators, which
pierce the open shadow roots that Panel and Bokeh draw into.
"""

from __future__ import annotations

from typing import Any

from .conftest import PAGE_LOAD_MS, wait_for_bokeh

#: A phone as in issue 10: 390 × 844 CSS px at 3 device pixels per px, touch, mobile UA.
PHONE = {
    "viewport": {"width": 390, "height": 844},
    "device_scale_factor": 3,
    "is_mobile": True,
    "has_touch": True,
    "user_agent": (
        "Mozilla/5.0 (iPhone; CPU iPhone OS 17_0 like Mac OS X) AppleWebKit/605.1.15 "
        "(KHTML, like Gecko) Version/17.0 Mobile/15E148 Safari/604.1"
    ),
}

#: JavaScript: font sizes (px) of the first visible elements of each kind, by kind.
FONT_SIZES_JS = """() => {
  const out = {};
  const kinds = [
    ['prose', (e) => e.tagName === 'P' && e.closest('.markdown, .bk-panel-models-markup-HTML, div') && e.innerText.length > 20],
    ['table', (e) => e.tagName === 'TD'],
    ['label', (e) => e.tagName === 'LABEL' && e.innerText.trim().length > 0],
    ['input', (e) => e.tagName === 'INPUT' && e.type !== 'checkbox' && e.type !== 'hidden'],
    ['select', (e) => e.tagName === 'SELECT'],
    ['button', (e) => e.tagName === 'BUTTON' && e.innerText.trim().length > 1],
    ['tab', (e) => e.classList && e.classList.contains('bk-tab')],
    ['math', (e) => e.classList && e.classList.contains('katex')],
  ];
  const walk = (root) => {
    for (const el of root.querySelectorAll('*')) {
      const r = el.getBoundingClientRect();
      if (r.width > 0 && r.height > 0) {
        for (const [k, f] of kinds) {
          if (!(k in out) && f(el)) out[k] = parseFloat(getComputedStyle(el).fontSize);
        }
      }
      if (el.shadowRoot) walk(el.shadowRoot);
    }
  };
  walk(document);
  return out;
}"""


#: JavaScript: press ``key`` on the ``index``-th slider handle of the page (shadow roots too).
ARROW_STEP_JS = """async ([index, key]) => {
  function deep(root, sel, acc) {
    for (const el of root.querySelectorAll(sel)) acc.push(el);
    for (const el of root.querySelectorAll('*')) if (el.shadowRoot) deep(el.shadowRoot, sel, acc);
    return acc;
  }
  deep(document, '.noUi-handle', [])[index].dispatchEvent(
    new KeyboardEvent('keydown', {key: key, bubbles: true}));
}"""


def boxes(page: Any, selector: str) -> list[dict[str, float]]:
    """Bounding boxes (CSS px, viewport coordinates) of the visible matches of ``selector``."""
    out = []
    loc = page.locator(selector)
    for i in range(loc.count()):
        b = loc.nth(i).bounding_box()
        if b and b["width"] > 0 and b["height"] > 0:
            out.append(b)
    return out


def plot_boxes(page: Any) -> list[dict[str, float]]:
    """Boxes of the Bokeh figures on screen (visible tab only: the tabs are dynamic)."""
    return [b for b in boxes(page, ".bk-Figure") if b["width"] > 50 and b["height"] > 50]


def goto(page: Any, url: str, timeout_ms: int = PAGE_LOAD_MS) -> None:
    """Open ``url`` and wait until the Bokeh documents exist and a plot is laid out."""
    page.goto(url, wait_until="load", timeout=timeout_ms)
    wait_for_bokeh(page, timeout_ms)
    wait_for_plots(page, timeout_ms)


def wait_for_plots(page: Any, timeout_ms: int = 60000) -> None:
    """Wait until at least one figure of the visible scene has a size."""
    page.locator(".bk-Figure").first.wait_for(state="visible", timeout=timeout_ms)
    page.wait_for_timeout(300)


#: JavaScript: True if the page or one of its scrolling boxes can scroll sideways.
SIDEWAYS_JS = """() => {
  const els = [document.scrollingElement, document.querySelector('#content'),
               document.querySelector('#main')].filter((e) => e != null);
  let moved = false;
  for (const e of els) {
    const old = e.scrollLeft;
    e.scrollLeft = 60;
    if (e.scrollLeft > 0) moved = true;
    e.scrollLeft = old;
  }
  return moved;
}"""

#: JavaScript: visible page elements (outside the plots' own canvases) beyond the right edge.
OUTSIDE_JS = """() => {
  const vw = window.innerWidth, out = [];
  const walk = (root) => {
    for (const el of root.children) {
      const cls = (el.className || '').toString();
      const r = el.getBoundingClientRect();
      if (r.width > 0 && r.height > 0 && r.right > vw + 1 && out.length < 10) {
        out.push(el.tagName + '.' + cls.slice(0, 50) + ' right=' + Math.round(r.right));
      }
      if (cls.includes('bk-Figure')) continue;  // a plot's insides are its own business
      if (getComputedStyle(el).overflowX !== 'visible') continue;  // scrolls inside its box
      if (el.shadowRoot) walk(el.shadowRoot);
      walk(el);
    }
  };
  walk(document.body);
  return out;
}"""


def sideways(page: Any) -> bool:
    """True if the page can be scrolled horizontally."""
    return bool(page.evaluate(SIDEWAYS_JS))


def outside(page: Any) -> list[str]:
    """Page elements that stick out beyond the right edge of the viewport (not plot parts)."""
    return list(page.evaluate(OUTSIDE_JS))


def scroll_width(page: Any) -> int:
    """The widest scroll width of the page and its scrolling boxes (#content, #main).

    Larger than the viewport means horizontal scrolling (or content cut off).
    """
    return int(
        page.evaluate(
            "() => Math.max(document.documentElement.scrollWidth,"
            " ...['#content', '#main'].map((s) => document.querySelector(s)?.scrollWidth ?? 0))"
        )
    )
