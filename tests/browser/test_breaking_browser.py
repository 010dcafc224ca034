"""Real-browser test of the breaking-waves scene: dragging γ across Γ changes the structure."""

from __future__ import annotations

import pytest

from .conftest import FIND_SOURCES_JS
from .test_explorer_browser import open_scene, sources

pytestmark = pytest.mark.browser


def strip_gamma(page) -> float:
    rows = [d for d in sources(page, "x", "y") if len(d["x"]) == 1 and set(d) == {"x", "y", "__id"}]
    assert rows
    return float(rows[0]["x"][0])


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
        page.wait_for_timeout(400)
        if abs(strip_gamma(page) - 0.715) > 1e-9:
            break
        page.keyboard.press("ArrowLeft")
    for _ in range(3):  # 0.72 → 0.735, across Γ = 0.7236
        page.keyboard.press("ArrowRight")
    page.wait_for_function(
        "(js) => eval(js)(['x', 'y']).some(d => d.x.length === 1 && d.x[0] > 0.73)",
        arg=FIND_SOURCES_JS,
        timeout=20000,
    )
    page.get_by_text("lens-tail (Γ < γ ≤ 1").first.wait_for(timeout=20000)
    # after the release the fig. 16 curve is redrawn for the new wave (the drag skips it)
    page.wait_for_function(
        "([js, t0]) => eval(js)(['z', 't', 'z_exit']).some("
        "d => d.t.length === t0.length && d.t.some((v, i) => Math.abs(v - t0[i]) > 1e-9))",
        arg=[FIND_SOURCES_JS, t_before],
        timeout=20000,
    )
    assert not con.errors, con.errors
