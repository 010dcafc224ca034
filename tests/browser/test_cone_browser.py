"""Real-browser test of the cone scene: run a short simulation in chromium and watch it finish.

The explorer is served in a background thread with only the cone tab; the page is opened with
``?scene=cone&sim_T=2&sim_n=80`` (the scene's URL parameters), the *Run simulation* button is
clicked, and the status line must report the finished run while the page stays responsive.
"""

from __future__ import annotations

import socket
import time

import pytest

pytestmark = pytest.mark.browser

CHROMIUM = "/usr/bin/chromium"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def cone_url():
    import panel as pn

    from app.scenes import scene_spec
    from app.shell import Explorer

    port = _free_port()

    def page():
        return Explorer(specs=[scene_spec("cone")]).template()

    server = pn.serve(
        {"/": page},
        port=port,
        address="127.0.0.1",
        show=False,
        threaded=True,
        start=True,
        websocket_origin=[f"127.0.0.1:{port}", f"localhost:{port}"],
    )
    deadline = time.time() + 30
    while time.time() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                break
        except OSError:
            time.sleep(0.2)
    yield f"http://127.0.0.1:{port}/"
    server.stop()


@pytest.fixture(scope="module")
def chromium_page(playwright):
    # pytest-playwright's session ``playwright`` fixture: one driver per worker, shared with
    # the other browser tests
    browser = playwright.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    yield page
    browser.close()


def test_cone_short_simulation_runs_in_browser(cone_url, chromium_page):
    page = chromium_page
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(cone_url + "?scene=cone&sim_T=2&sim_n=80&Q=25", timeout=60_000)
    page.get_by_text("No simulation yet.").wait_for(timeout=60_000)
    page.get_by_role("button", name="Run simulation").click()
    status = page.get_by_text("mass error")
    status.wait_for(timeout=60_000)
    text = status.inner_text()
    assert "t = 2.0 s" in text and "front at" in text
    # the steady theory still updates while the page is live: the summary table is shown
    assert page.get_by_text("h_crit = (2πkU₀)^-2/5").count() >= 1
    assert not errors, errors


def test_cone_cancel_in_browser(cone_url, chromium_page):
    page = chromium_page
    page.goto(cone_url + "?scene=cone&sim_T=40&sim_n=600&Q=30", timeout=60_000)
    page.get_by_text("No simulation yet.").wait_for(timeout=60_000)
    page.get_by_role("button", name="Run simulation").click()
    page.get_by_text("Running Q = 30").wait_for(timeout=30_000)
    page.get_by_role("button", name="Cancel").click()
    page.get_by_text("Simulation cancelled.").wait_for(timeout=60_000)
