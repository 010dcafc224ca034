"""Real-browser test of the breaking-waves scene: dragging γ across Γ changes the structure."""

from __future__ import annotations

import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout

from .conftest import FIND_SOURCES_JS
from .test_explorer_browser import open_scene, sources

pytestmark = pytest.mark.browser


#: JavaScript predicate: ``d`` is the current-γ marker of the structure strip (one row: the
#: marker at x = γ and its label "current γ = …", drawn by the scatter and the LabelSet).
IS_MARKER_JS = "(d) => d.x.length === 1 && String(d.label[0]).startsWith('current γ = ')"


def strip_gamma(page) -> float:
    """γ of the current-γ marker on "structure against γ" (its label names the same γ)."""
    rows = [
        d
        for d in sources(page, "x", "y", "label")
        if len(d["x"]) == 1 and str(d["label"][0]).startswith("current γ = ")
    ]
    assert len(rows) == 1, rows
    g = float(rows[0]["x"][0])
    assert float(rows[0]["label"][0].removeprefix("current γ = ")) == pytest.approx(g, abs=5e-4)
    return g


def curve_times(page) -> list[float]:
    rows = [d for d in sources(page, "z", "t", "z_exit") if len(d["t"]) > 1]
    assert rows
    return [float(v) for v in rows[0]["t"]]


def test_drag_gamma_across_Gamma_changes_structure(page, explorer_url):
    con = open_scene(page, explorer_url, "scene=breaking&gamma=0.715&alpha=0.5&Sr=1&profile=linear")
    page.get_by_text("non-convex lens (1/2 < γ ≤ Γ").first.wait_for(timeout=30000)
    assert strip_gamma(page) == pytest.approx(0.715)
    t_before = curve_times(page)
    handles = page.locator(".noUi-handle")
    for i in range(handles.count()):  # the γ slider is the one that moves the strip marker
        handles.nth(i).focus()
        page.keyboard.press("ArrowRight")
        try:  # the marker follows within a round trip to the server, or this is not γ
            page.wait_for_function(
                "([js, is]) => eval(js)(['x', 'y', 'label']).some("
                "d => eval(is)(d) && Math.abs(d.x[0] - 0.715) > 1e-9)",
                arg=[FIND_SOURCES_JS, IS_MARKER_JS],
                timeout=10000,
            )
            break
        except PlaywrightTimeout:
            page.keyboard.press("ArrowLeft")
    assert strip_gamma(page) == pytest.approx(0.72)
    for _ in range(3):  # 0.72 → 0.735, across Γ = 0.7236
        page.keyboard.press("ArrowRight")
    page.wait_for_function(
        "([js, is]) => eval(js)(['x', 'y', 'label']).some(d => eval(is)(d) && d.x[0] > 0.73)",
        arg=[FIND_SOURCES_JS, IS_MARKER_JS],
        timeout=20000,
    )
    assert strip_gamma(page) == pytest.approx(0.735)
    page.get_by_text("lens-tail (Γ < γ ≤ 1").first.wait_for(timeout=20000)
    # after the release the fig. 16 curve is redrawn for the new wave (the drag skips it)
    page.wait_for_function(
        "([js, t0]) => eval(js)(['z', 't', 'z_exit']).some("
        "d => d.t.length === t0.length && d.t.some((v, i) => Math.abs(v - t0[i]) > 1e-9))",
        arg=[FIND_SOURCES_JS, t_before],
        timeout=20000,
    )
    assert not con.errors, con.errors
