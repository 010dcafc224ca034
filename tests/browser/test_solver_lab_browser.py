"""Real-browser test of the solver lab: a finite-volume run finishes and is plotted.

The page is the real ``panel serve app`` (fixture ``explorer_url``) opened on the solver-lab
tab with the issue's PyClaw failure case in the URL; the plotted profile is read back from
BokehJS and compared with ``segcore.numerics.run_problem``.
"""

from __future__ import annotations

import numpy as np
import pytest

from segcore.numerics.problems import run_problem

from .conftest import FIND_SOURCES_JS, PAGE_LOAD_MS, wait_for_bokeh

pytestmark = pytest.mark.browser


def test_solver_lab_run_in_browser(page, explorer_url):
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"pageerror: {e}"))
    page.set_viewport_size({"width": 1400, "height": 1000})
    # the scene's own URL keys are solver-lab.<name> (docs/url.md)
    q = (
        "scene=solver-lab&solver-lab.problem=homogeneous&solver-lab.gamma=0.9"
        "&solver-lab.value=0.8&solver-lab.Sr=0.5&solver-lab.xi=4&solver-lab.n=300"
    )
    page.goto(f"{explorer_url}?{q}", wait_until="load", timeout=PAGE_LOAD_MS)
    wait_for_bokeh(page, 60_000)
    page.get_by_text("Done").first.wait_for(timeout=90_000)
    assert page.get_by_text("Ignored URL parameters").count() == 0  # every key was taken
    srcs = page.evaluate(FIND_SOURCES_JS, ["psi", "phi", "exact", "err"])
    srcs = [d for d in srcs if len(d["psi"]) == 300]
    assert srcs, "the profile did not reach the browser"
    ref = run_problem("homogeneous", n=300, gamma=0.9, phi0=0.8, Sr=0.5, xi=4.0)
    np.testing.assert_allclose(srcs[0]["phi"], ref["profile"]["phi"], atol=1e-12)
    np.testing.assert_allclose(srcs[0]["exact"], ref["profile"]["phi_exact"], atol=1e-12)
    page.get_by_text(f"{ref['l1_error']:.3e}").first.wait_for(timeout=10_000)
    assert not errors, errors
