"""Real-browser tests of the cone scene: a short simulation runs, finishes and is plotted.

The page is the real ``panel serve app`` (fixture ``explorer_url``) opened on the cone tab with
``?scene=cone&cone.sim_T=2&cone.sim_n=80&cone.Q=25`` (the scene's own URL keys are
``cone.<name>``, docs/url.md).  The plotted data are read
back from BokehJS and compared with ``segcore``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from segcore.cone.steady import SteadyCone

from .conftest import FIND_SOURCES_JS, PAGE_LOAD_MS, wait_for_bokeh

pytestmark = pytest.mark.browser


def _open(page: Any, url: str, query: str) -> list[str]:
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"pageerror: {e}"))
    page.set_viewport_size({"width": 1400, "height": 1000})
    page.goto(f"{url}?{query}", wait_until="load", timeout=PAGE_LOAD_MS)
    wait_for_bokeh(page, 60_000)
    page.get_by_text("No simulation yet.").wait_for(timeout=60_000)
    # every key of the query was taken (an ignored key would leave its default on screen)
    assert page.get_by_text("Ignored URL parameters").count() == 0
    return errors


def _sources(page: Any, *cols: str) -> list[dict[str, Any]]:
    return page.evaluate(FIND_SOURCES_JS, list(cols))


def test_cone_short_simulation_runs_in_browser(page, explorer_url):
    errors = _open(page, explorer_url, "scene=cone&cone.sim_T=2&cone.sim_n=80&cone.Q=25")
    # the steady profile (5.59a) for the URL's Q is on screen
    steady = [d for d in _sources(page, "r", "h", "u", "Fr") if len(d["r"]) > 100]
    assert steady
    r = np.asarray(steady[0]["r"]) * 1e-3
    np.testing.assert_allclose(np.asarray(steady[0]["h"]) * 1e-3, SteadyCone(25e-6).h(r), rtol=1e-9)
    page.get_by_role("button", name="Run simulation").click()
    status = page.get_by_text("mass error")
    status.wait_for(timeout=90_000)
    text = status.inner_text()
    assert "t = 2.0 s" in text and "front at" in text
    # the animated h(r, t) and the front r_f(t) reached the browser
    frame = [d for d in _sources(page, "r", "h", "u") if set(d) == {"r", "h", "u", "__id"}]
    assert frame and len(frame[0]["r"]) == 80 and max(frame[0]["h"]) > 0.5
    front = _sources(page, "t", "rf", "speed")
    assert front and front[0]["t"][-1] == pytest.approx(2.0)
    assert np.all(np.diff(front[0]["rf"]) >= -1e-9)
    assert not errors, errors


def test_cone_cancel_in_browser(page, explorer_url):
    errors = _open(page, explorer_url, "scene=cone&cone.sim_T=40&cone.sim_n=600&cone.Q=30")
    page.get_by_role("button", name="Run simulation").click()
    page.get_by_text("Running Q = 30").wait_for(timeout=30_000)
    page.get_by_role("button", name="Cancel").click()
    page.get_by_text("Simulation cancelled.").wait_for(timeout=60_000)
    assert not errors, errors
