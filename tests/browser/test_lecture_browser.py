"""Lecture mode in a real browser (issue 10, J): ``?lecture=2`` opens step 2, → goes on.

The step is in the URL, so a teacher can hand out one link per step; the arrow keys step
the lecture unless the focus is in a widget (a focused slider keeps its arrow keys).
"""

from __future__ import annotations

import pytest
from playwright.sync_api import expect

from app.lecture import STEPS

from .page_helpers import goto

pytestmark = pytest.mark.browser


def blur(page) -> None:
    """Move the focus out of any widget (key presses then go to the page)."""
    page.evaluate(
        "() => { let e = document.activeElement;"
        " while (e && e.shadowRoot && e.shadowRoot.activeElement) e = e.shadowRoot.activeElement;"
        " if (e && e.blur) e.blur(); if (document.activeElement && document.activeElement.blur)"
        " document.activeElement.blur(); }"
    )


def test_lecture_link_opens_its_step_and_arrow_keys_follow(browser, explorer_url):
    ctx = browser.new_context(viewport={"width": 1366, "height": 768})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        goto(page, f"{explorer_url}?lecture=2")
        n = len(STEPS)
        page.get_by_text(f"step 2 of {n}").wait_for(timeout=30000)
        assert page.get_by_text(f"step 2 of {n}: {STEPS[1].title}").count() == 1
        assert "bk-active" in (
            page.locator(".bk-tab", has_text="Homogeneous inflow").get_attribute("class") or ""
        )
        page.wait_for_function("() => window.location.search.includes('lecture=2')", timeout=20000)
        # the step's preset was applied: the scene's preset menu shows it
        expect(page.locator("select").first).to_have_value(STEPS[1].preset, timeout=20000)

        blur(page)  # focus outside any widget
        page.keyboard.press("ArrowRight")
        page.get_by_text(f"step 3 of {n}").wait_for(timeout=30000)
        page.wait_for_function(
            "() => window.location.search.includes('lecture=3') && window.location.search.includes('scene=graded')",
            timeout=30000,
        )
        assert "bk-active" in (
            page.locator(".bk-tab", has_text="Normally graded inflow").get_attribute("class") or ""
        )

        # a focused slider keeps its arrow keys: the step does not change
        page.locator(".noUi-handle").first.focus()
        page.keyboard.press("ArrowLeft")
        page.wait_for_timeout(1500)
        assert "lecture=3" in page.evaluate("() => window.location.search")

        blur(page)
        page.keyboard.press("ArrowLeft")
        page.get_by_text(f"step 2 of {n}").wait_for(timeout=30000)
        page.wait_for_function("() => window.location.search.includes('lecture=2')", timeout=20000)
        assert not errors, errors
    finally:
        ctx.close()


def test_malformed_lecture_value_is_ignored(browser, explorer_url):
    ctx = browser.new_context(viewport={"width": 1366, "height": 768})
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene=flux&lecture=<b>9</b>")
        assert page.get_by_text("Lecture, step").count() == 0
        assert page.locator("b", has_text="9").count() == 0  # nothing of the URL is rendered
        assert "bk-active" in (
            page.locator(".bk-tab", has_text="Flux functions").get_attribute("class") or ""
        )
    finally:
        ctx.close()
