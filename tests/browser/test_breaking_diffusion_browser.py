"""Real-browser test of the D_r overlay of the breaking-wave scene (part 4 (1.1) with
remixing): a link with ``Dr`` and ``breaking.station`` draws the diffusive profile at the
station (cell averages in [0, 1], small grains at the base, large on top), and the D_r slider
redraws it."""

from __future__ import annotations

import pytest

from .conftest import FIND_SOURCES_JS
from .test_diffusion_browser import _open
from .test_explorer_browser import sources

pytestmark = pytest.mark.browser

#: Points of the drawn step profile on the release grid: 2 per cell, 32 cells in z.
N = 64


def test_Dr_link_draws_the_wave_profile_and_the_slider_moves_it(page, explorer_url):
    con = _open(page, explorer_url, "scene=breaking&gamma=0.9&alpha=0.5&Sr=1&profile=linear"
                "&Dr=0.0125&breaking.station=-0.2")  # fmt: skip
    found = page.wait_for_function(
        "([js, n]) => { const d = eval(js)(['phi', 'z']).filter((d) => d.phi.length === n);"
        " return d.length ? d[0].phi : null; }",
        arg=[FIND_SOURCES_JS, N],
        timeout=60000,
    )
    before = found.json_value()
    assert min(before) >= 0.0 and max(before) <= 1.0
    assert before[0] > 0.9 and before[-1] < 0.1  # small grains at the base, large on top
    # γ, α, S_r, H_up, H_down, then D_r in the sidebar
    handle = page.locator(".noUi-handle").nth(5)
    assert handle.get_attribute("aria-valuetext").startswith("0.01")
    handle.focus()
    for _ in range(2):
        page.keyboard.press("ArrowRight")  # D_r 0.0125 → 0.0135
    page.wait_for_function("() => location.search.includes('Dr=0.0135')", timeout=30000)
    # wait for the release grid's profile of the new D_r, read in the same script
    changed = page.wait_for_function(
        "([js, b, n]) => { const d = eval(js)(['phi', 'z']).filter((d) => d.phi.length === n"
        " && d.phi.some((v, i) => Math.abs(v - b[i]) > 1e-6)); return d.length ? d[0].phi : null; }",
        arg=[FIND_SOURCES_JS, before, N],
        timeout=60000,
    )
    after = changed.json_value()
    assert min(after) >= 0.0 and max(after) <= 1.0
    assert after[0] < before[0]  # more remixing: fewer small grains in the basal cell
    assert len([d for d in sources(page, "phi", "z") if len(d["phi"]) == N]) >= 1
    assert not con.errors, con.errors
