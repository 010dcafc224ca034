"""Real-browser tests of the explorer (pytest-playwright on /usr/bin/chromium).

The page is served by ``panel serve app`` (fixture ``explorer_url``).  The tests read the
plotted data back from BokehJS (``window.Bokeh.documents``), move sliders with the keyboard
on the focused slider handle (what a user does with the arrow keys), and check that the
plots follow while the page logs no console errors.
"""

from __future__ import annotations

import re
from typing import Any

import pytest

from .conftest import FIND_SOURCES_JS, IMAGE_SUMS_JS, PAGE_LOAD_MS, wait_for_bokeh

pytestmark = pytest.mark.browser


class Console:
    """Collects console errors and uncaught page errors."""

    def __init__(self, page: Any) -> None:
        self.errors: list[str] = []
        page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: self.errors.append(f"pageerror: {e}"))


def sources(page: Any, *cols: str) -> list[dict[str, Any]]:
    return page.evaluate(FIND_SOURCES_JS, list(cols))


def marker(page: Any, x: str, y: str) -> tuple[float, float]:
    """The current-point marker of a parameter diagram (a one-row source with x and y)."""
    rows = [d for d in sources(page, x, y) if len(d[x]) == 1 and set(d) == {x, y, "__id"}]
    assert rows, f"no marker source with columns {x}, {y}"
    return float(rows[0][x][0]), float(rows[0][y][0])


def open_scene(page: Any, url: str, query: str) -> Console:
    con = Console(page)
    # tall enough for every figure of a scene to be in the window: the explorer redraws only
    # the figures in view (tests/browser/test_view_gating_browser.py tests that part)
    page.set_viewport_size({"width": 1400, "height": 4000})
    # "load": the page and its scripts are in (the session's document is built before the
    # page is sent, which takes long on a busy machine); then wait for the Bokeh documents
    page.goto(f"{url}?{query}", wait_until="load", timeout=PAGE_LOAD_MS)
    wait_for_bokeh(page, 60_000)
    page.wait_for_timeout(500)
    return con


def test_page_loads_without_errors(page, explorer_url):
    con = open_scene(page, explorer_url, "scene=flux")
    tabs = page.locator(".bk-tab").all_inner_texts()
    for title in ("Flux functions", "Homogeneous inflow", "Normally graded inflow"):
        assert title in tabs
    # the flux curve is drawn: −F has its minimum −1/4 (max F = 1/4, part 2 §3)
    curves = [d for d in sources(page, "phi", "F", "negF") if len(d["phi"]) > 100]
    assert curves and min(curves[0]["negF"]) == pytest.approx(-0.25, abs=1e-6)
    assert page.locator(".katex, mjx-container").count() > 0  # equations typeset as mathematics
    assert not con.errors, con.errors


def test_slider_drag_redraws_in_place(page, explorer_url):
    con = open_scene(page, explorer_url, "scene=homogeneous&gamma=0.9&phi0=0.5&Sr=0.5")
    assert marker(page, "gamma", "phi0") == (0.9, 0.5)
    sums0 = page.evaluate(IMAGE_SUMS_JS)
    before = dict((i, s) for i, _, s in sums0)
    full_before = next(s for _, n, s in sums0 if n == 400 * 200)
    handles = page.locator(".noUi-handle")
    assert handles.count() >= 2
    handle = handles.nth(1)  # γ, then φ₀ in the sidebar
    handle.focus()
    for _ in range(10):
        page.keyboard.press("ArrowRight")  # 10 steps of 0.005
    page.wait_for_function(
        "(js) => { const f = eval(js); return f(['gamma', 'phi0']).some(d => d.phi0.length === 1 && Math.abs(d.phi0[0] - 0.55) < 1e-9); }",
        arg=FIND_SOURCES_JS,
        timeout=15000,
    )
    g, p0 = marker(page, "gamma", "phi0")
    assert g == 0.9 and p0 == pytest.approx(0.55, abs=1e-9)
    # each arrow-key step sends its release too (value_throttled): the field is full resolution
    page.wait_for_function(
        "([js, s0]) => eval(js)().some(([id, n, s]) => n === 80000 && Math.abs(s - s0) > 1)",
        arg=[IMAGE_SUMS_JS, full_before],
        timeout=15000,
    )
    page.wait_for_timeout(300)
    sums = page.evaluate(IMAGE_SUMS_JS)
    after = dict((i, s) for i, _, s in sums)
    assert set(after) == set(before)  # the same image sources (updated in place)
    assert any(abs(after[i] - before[i]) > 1.0 for i in before)
    # ξ_F marker follows (5.13): ξ_F = φ₀/(−S_r F′(1)) for φ₀ > φ_D
    now = [d for d in sources(page, "phi0", "xi", "label") if len(d["xi"]) == 1]
    A = 1.0 / (4 * 0.3504 * (1 - 0.3504) * (1 - 0.9 * 0.3504))
    assert now[0]["xi"][0] == pytest.approx(0.55 / (0.5 * A * 0.1), rel=2e-3)
    page.wait_for_function("() => location.search.includes('phi0=0.55')", timeout=15000)
    assert "phi0=0.55" in page.url
    assert not con.errors, con.errors


def test_a_mouse_drag_is_coarse_until_the_handle_is_let_go(page, explorer_url):
    """Bokeh's slider sends ``value`` while the handle moves, ``value_throttled`` on release
    (``app/scenes/drag.py``): the (x, z) field is half resolution (200 × 100) during the
    drag and full resolution (400 × 200) once the mouse button is up."""
    con = open_scene(page, explorer_url, "scene=homogeneous&gamma=0.9&phi0=0.5&Sr=0.5")
    handle = page.locator(".noUi-handle").nth(1)  # φ₀
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for dx in range(4, 60, 4):
        page.mouse.move(x + dx, y)
        page.wait_for_timeout(60)
    has = "([js, n]) => eval(js)().some(([id, m, s]) => m === n)"
    page.wait_for_function(has, arg=[IMAGE_SUMS_JS, 200 * 100], timeout=15000)
    page.wait_for_timeout(800)  # held still, the button down: no refinement yet
    assert page.evaluate(has, [IMAGE_SUMS_JS, 200 * 100])
    assert not page.evaluate(has, [IMAGE_SUMS_JS, 400 * 200])
    page.mouse.up()
    page.wait_for_function(has, arg=[IMAGE_SUMS_JS, 400 * 200], timeout=15000)
    assert not con.errors, con.errors


def test_url_parameters_set_the_view(page, explorer_url):
    con = open_scene(page, explorer_url, "scene=graded&gamma=0.35&psiA=0.5&Sr=0.5")
    assert marker(page, "gamma", "psiA") == (0.35, 0.5)
    assert page.get_by_text('structure = "convex"').count() == 1
    con2 = Console(page)
    page.locator(".bk-tab", has_text="Homogeneous inflow").click()
    page.wait_for_function(
        "(js) => eval(js)(['gamma', 'phi0']).some(d => d.gamma.length === 1 && d.gamma[0] === 0.35)",
        arg=FIND_SOURCES_JS,
        timeout=15000,
    )
    assert marker(page, "gamma", "phi0") == (0.35, 0.5)  # shared controls across scenes
    # the address bar follows the tab once the change settles (URL_DELAY_MS after it)
    page.wait_for_function("() => location.search.includes('scene=homogeneous')", timeout=15000)
    assert "scene=homogeneous" in page.url
    assert not (con.errors + con2.errors), con.errors + con2.errors


def test_bad_url_value_shows_alert(page, explorer_url):
    # a URL value outside its declared range is ignored (the default stays) with a warning
    con = open_scene(page, explorer_url, "scene=homogeneous&phi0=1.5")
    msg = page.get_by_text(re.compile(r"phi0 must be a finite number in \[0, 1\], got 1\.5"))
    msg.first.wait_for(timeout=15000)
    assert msg.first.is_visible()
    assert marker(page, "gamma", "phi0") == (0.9, 0.5)
    assert not con.errors, con.errors


def test_click_on_phase_diagram_sets_the_point(page, explorer_url):
    con = open_scene(page, explorer_url, "scene=homogeneous&gamma=0.9&phi0=0.5")
    canvas = page.locator(".bk-Figure").first
    box = canvas.bounding_box()
    assert box is not None
    # click in the left part of the plot frame: γ becomes clearly smaller than 0.9
    page.mouse.click(box["x"] + box["width"] * 0.25, box["y"] + box["height"] * 0.5)
    page.wait_for_function(
        "(js) => eval(js)(['gamma', 'phi0']).some(d => d.gamma.length === 1 && d.gamma[0] < 0.6)",
        arg=FIND_SOURCES_JS,
        timeout=15000,
    )
    assert not con.errors, con.errors
