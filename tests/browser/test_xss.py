"""Nothing a visitor puts in the URL is rendered as markup (issue 9 A), and the served
responses carry the security headers of ``app/security.py``.

One page per scene: every URL key of the scene (the shared controls, the scene's own
``<slug>.<name>`` keys, ``preset``) gets one of the payloads below (script tags, event-handler
attributes, a backtick code span, a Markdown link, KaTeX/MathJax ``\\href``).  Each payload
would set ``window.__xss``, open a dialog or create an element with an ``xss-`` id if it were
rendered; the test asserts that none of that happens, that the page still renders the scene
with the escaped warning, and that the Content-Security-Policy reports no violation.
"""

from __future__ import annotations

import urllib.request
from itertools import cycle
from typing import Any
from urllib.parse import urlencode

import pytest

from app.controls import URL_PARAMETERS
from app.scenes import SCENES
from app.security import HEADERS
from app.urlstate import url_key

from .conftest import wait_for_bokeh

pytestmark = pytest.mark.browser

PAYLOADS = [
    "<script>window.__xss=1</script>",
    '<img id=xss-img src=x onerror="window.__xss=2;alert(document.domain)">',
    '<svg id=xss-svg onload="window.__xss=3"></svg>',
    '<details id=xss-details open ontoggle="window.__xss=4">x</details>',
    "`<img id=xss-tick src=x onerror=window.__xss=5>`",
    "[click](javascript:window.__xss=6)",
    "$$\\href{javascript:window.__xss=7}{x}$$",
    "\\(\\href{javascript:window.__xss=8}{y}\\)",
    "*a*{#xss-attr onclick=window.__xss=9}",
    "<a id=xss-a href=javascript:window.__xss=10>x</a>",
]

#: Elements a rendered payload would create, searched in every shadow root too.
FIND_INJECTED_JS = """() => {
  const sel = '[id^="xss-"], a[href^="javascript:"], [onerror], [onload], [ontoggle]';
  const found = [];
  const walk = (root) => {
    for (const el of root.querySelectorAll(sel)) found.push(el.outerHTML.slice(0, 120));
    for (const el of root.querySelectorAll('*')) if (el.shadowRoot) walk(el.shadowRoot);
  };
  walk(document);
  return {found, xss: window.__xss === undefined ? null : window.__xss};
}"""

#: Visible text anywhere in the page, shadow roots included.
TEXT_JS = """() => {
  let out = '';
  const walk = (root) => {
    for (const el of root.querySelectorAll('*')) {
      if (el.shadowRoot) walk(el.shadowRoot);
    }
    out += ' ' + (root.body ? root.body.innerText : root.textContent);
  };
  walk(document);
  return out;
}"""


def _keys(slug: str) -> list[str]:
    cls = next(s for s in SCENES if s.slug == slug).load()
    return [*URL_PARAMETERS, *(url_key(slug, n) for n in cls.url_parameters), "preset"]


def _visit(page: Any, url: str) -> tuple[list[str], list[str]]:
    dialogs: list[str] = []
    errors: list[str] = []
    page.on("dialog", lambda d: (dialogs.append(d.message), d.dismiss()))
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.goto(url, wait_until="domcontentloaded", timeout=120_000)
    wait_for_bokeh(page, timeout_ms=120_000)
    page.wait_for_function(
        "(js) => eval(js)().includes('Ignored URL parameters')", arg=TEXT_JS, timeout=60_000
    )
    page.wait_for_timeout(400)  # let any onerror/onload/ontoggle fire
    return dialogs, errors


@pytest.mark.slow  # one page load per scene (a few seconds each on an idle machine)
@pytest.mark.parametrize("spec", SCENES, ids=lambda s: s.slug)
def test_payloads_in_every_url_key_are_inert(page, explorer_url, spec):
    payloads = cycle(PAYLOADS)
    query = urlencode([("scene", spec.slug), *((k, next(payloads)) for k in _keys(spec.slug))])
    dialogs, errors = _visit(page, f"{explorer_url}?{query}")
    injected = page.evaluate(FIND_INJECTED_JS)
    assert not dialogs, dialogs
    assert injected == {"found": [], "xss": None}, injected
    # the scene rendered (its tab is the active one) and the payload text is shown literally
    active = page.locator(".bk-tab.bk-active").inner_text()
    assert active == spec.title
    text = page.evaluate(TEXT_JS)
    assert "Ignored URL parameters" in text and ("<img" in text or "<script>" in text)
    csp = [e for e in errors if "Content Security Policy" in e]
    assert not csp, csp


def test_payload_as_scene_falls_back_to_the_first_scene(page, explorer_url):
    query = urlencode({"scene": PAYLOADS[1], "family": PAYLOADS[0], "profile": PAYLOADS[3]})
    dialogs, _ = _visit(page, f"{explorer_url}?{query}")
    assert not dialogs and page.evaluate(FIND_INJECTED_JS) == {"found": [], "xss": None}
    assert page.locator(".bk-tab.bk-active").inner_text() == SCENES[0].title


@pytest.mark.parametrize("path", ["/app", "/liveness"])
def test_security_headers(explorer_url, path):
    base = explorer_url.rsplit("/app", 1)[0]
    with urllib.request.urlopen(base + path, timeout=20) as r:
        assert r.status == 200
        for name, value in HEADERS.items():
            assert r.headers.get(name) == value, name
    assert "default-src 'self'" in HEADERS["Content-Security-Policy"]
