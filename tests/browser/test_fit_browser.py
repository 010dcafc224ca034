"""Real-browser test of "Fit your data": the synthetic example loads with one click, the fit
runs in the background and the parameter table and the data points reach the page."""

from __future__ import annotations

import re
from importlib import resources

import numpy as np
import pytest

from segcore.fit import parse_csv

from .conftest import FIND_SOURCES_JS, wait_for_bokeh

pytestmark = pytest.mark.browser


def test_fit_example_in_browser(page, explorer_url):
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"pageerror: {e}"))
    page.set_viewport_size({"width": 1400, "height": 1000})
    page.goto(f"{explorer_url}?scene=fit", wait_until="networkidle", timeout=180_000)
    wait_for_bokeh(page, timeout_ms=120_000)
    page.get_by_role("button", name="Load the synthetic example").click()
    page.get_by_text("Done").first.wait_for(timeout=240_000)
    table = page.locator("table", has_text="95 % interval").first
    table.wait_for(timeout=20_000)
    text = table.inner_text()
    assert "γ" in text and "φ₀" in text and "S_r" in text
    # the shown γ lies near the example's true γ = 0.9 (stated in its header)
    gamma = float(re.search(r"γ\s+([0-9.]+)", text).group(1))
    assert abs(gamma - 0.9) < 0.05
    raw = resources.files("segcore").joinpath("data", "fit_example_homogeneous.csv").read_bytes()
    data = parse_csv(raw)
    pts = [d for d in page.evaluate(FIND_SOURCES_JS, ["x", "z", "phi"]) if len(d["x"]) == data.n]
    assert pts, "the data points did not reach the browser"
    np.testing.assert_allclose(pts[0]["phi"], data.phi, atol=1e-12)
    page.get_by_text("synthetic").first.wait_for(timeout=5_000)
    assert not errors, errors
