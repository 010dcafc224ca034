"""Real-browser test of the D_r overlay of the homogeneous inflow scene (part 2 §5 with
remixing): a link with ``Dr`` draws the diffusive profile, which conserves the inflow's mass
(no flux through the walls: the cell mean stays φ₀), and the D_r slider redraws it."""

from __future__ import annotations

import pytest

from .conftest import FIND_SOURCES_JS, wait_for_bokeh
from .test_explorer_browser import Console, sources

pytestmark = pytest.mark.browser

#: JavaScript: the mean of the diffusive profile (the source with columns phi, z of N rows).
_PROFILE_JS = """([js, n]) => {
  const d = eval(js)(['phi', 'z']).filter((d) => d.phi.length === n);
  return d.length ? d.map((x) => x.phi.reduce((a, b) => a + b, 0) / n) : null;
}"""


def _open(page, url: str, query: str) -> Console:
    """As ``open_scene``, with room for a slow first page on a loaded machine."""
    con = Console(page)
    # tall enough for every figure of a scene to be in the window: the explorer redraws only
    # the figures in view (tests/browser/test_view_gating_browser.py tests that part)
    page.set_viewport_size({"width": 1400, "height": 4000})
    page.goto(f"{url}?{query}", wait_until="networkidle", timeout=180000)
    wait_for_bokeh(page, 120000)
    return con


def _profiles(page, n: int) -> list[list[float]]:
    return [d["phi"] for d in sources(page, "phi", "z") if len(d["phi"]) == n]


def test_Dr_link_draws_the_diffusive_profile_and_the_slider_moves_it(page, explorer_url):
    con = _open(page, explorer_url, "scene=homogeneous&phi0=0.5&Dr=0.004&homogeneous.station=3")
    page.wait_for_function(_PROFILE_JS, arg=[FIND_SOURCES_JS, 160], timeout=30000)
    (before,) = _profiles(page, 160)
    assert sum(before) / 160 == pytest.approx(0.5, abs=1e-9)  # mass of the inflow, φ₀ = 0.5
    assert max(before) - min(before) > 0.9  # segregated: small grains below, large above
    handle = page.locator(".noUi-handle").nth(3)  # γ, φ₀, S_r, then D_r in the sidebar
    handle.focus()
    for _ in range(4):
        page.keyboard.press("ArrowRight")  # D_r 0.004 → 0.006
    # the keys move D_r in four steps; each redraws the overlay on the coarse (dragging) grid
    # first and then on the fine one, so wait for the last value, then read the fine profile
    # in the same script that finds it (the source may be swapped between two reads)
    page.wait_for_function("() => location.search.includes('Dr=0.006')", timeout=30000)
    found = page.wait_for_function(
        "([js, b, n]) => { const d = eval(js)(['phi', 'z']).filter((d) => "
        "d.phi.length === n); return d.length && d[0].phi[0] < b - 1e-4 ? d[0].phi : null; }",
        arg=[FIND_SOURCES_JS, before[0], 160],
        timeout=30000,
    )
    after = found.json_value()
    assert sum(after) / 160 == pytest.approx(0.5, abs=1e-9)
    assert after[0] < before[0]  # more remixing: fewer small grains in the basal cell
    assert not con.errors, con.errors
