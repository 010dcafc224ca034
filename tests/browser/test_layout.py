"""The explorer's page in a real browser at 1366×768, 1920×1080 (projector) and 390×844.

Issue 10, D–F: projector mode scales every text and shows at most two plots per row with
the main figure above the fold; a phone lays the page out at its own width with plots at
full width; every scene's tab is on screen and clickable at 1366 px.
"""

from __future__ import annotations

import re
from collections import Counter

import pytest
from playwright.sync_api import expect

from app.scenes import SCENES
from app.theme_css import PROJECTOR_CLASS

from .page_helpers import (
    FONT_SIZES_JS,
    PHONE,
    boxes,
    goto,
    outside,
    plot_boxes,
    scroll_width,
    sideways,
    wait_for_plots,
)

pytestmark = pytest.mark.browser

TITLES = [s.title for s in SCENES]
ACTIVE = re.compile(r"\bbk-active\b")

#: Known gaps on a phone: scene → pattern of the only elements allowed past the right edge
#: (none: the cone's player, once 380 px wide, now stretches up to that width).
KNOWN_PHONE_GAPS: dict[str, re.Pattern[str]] = {}


def projector_on(page) -> bool:
    return bool(
        page.evaluate(f"() => document.documentElement.classList.contains('{PROJECTOR_CLASS}')")
    )


def test_every_tab_is_on_screen_and_clickable_at_1366(browser, explorer_url):
    ctx = browser.new_context(viewport={"width": 1366, "height": 768})
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene=flux")
        tabs = page.locator(".bk-tab")
        assert tabs.all_inner_texts() == TITLES
        for i in range(tabs.count()):
            b = tabs.nth(i).bounding_box()
            assert b is not None, TITLES[i]
            assert 0 <= b["x"] and b["x"] + b["width"] <= 1366, (TITLES[i], b)
            assert 0 <= b["y"] and b["y"] + b["height"] <= 768, (TITLES[i], b)
            tabs.nth(i).click(trial=True, timeout=5000)  # visible, stable, not covered
        assert scroll_width(page) <= 1366
        last = tabs.nth(len(TITLES) - 1)
        last.click()
        expect(last).to_have_class(ACTIVE, timeout=90000)
        page.wait_for_function(
            "(slug) => window.location.search.includes('scene=' + slug)",
            arg=SCENES[-1].slug,
            timeout=60000,
        )
    finally:
        ctx.close()


def test_projector_scales_all_text_and_puts_plots_first_at_1366(browser, explorer_url):
    ctx = browser.new_context(viewport={"width": 1366, "height": 768})
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene=homogeneous")
        assert not projector_on(page)
        before = page.evaluate(FONT_SIZES_JS)
        assert {"prose", "table", "label", "input", "select", "button", "tab"} <= set(before)
        page.locator(".bk-Checkbox", has_text="Projector mode").locator("input").check()
        page.wait_for_function(
            f"() => document.documentElement.classList.contains('{PROJECTOR_CLASS}')",
            timeout=20000,
        )
        page.wait_for_timeout(800)
        after = page.evaluate(FONT_SIZES_JS)
        for kind, px in before.items():
            assert after[kind] >= 1.4 * px - 0.01, (kind, px, after[kind])
        plots = plot_boxes(page)
        assert plots, "no plot on screen"
        rows = Counter(round(b["y"]) for b in plots)
        assert max(rows.values()) <= 2, rows
        first = min(plots, key=lambda b: (b["y"], b["x"]))
        assert first["y"] + first["height"] <= 768, first  # the main figure above the fold
        # the sidebar can be hidden (☰): the plots then get the whole width
        width_with_sidebar = first["width"]
        page.locator("#sidebar-toggle").click()
        page.wait_for_function(
            "() => document.querySelector('#sidebar').getBoundingClientRect().width < 5",
            timeout=20000,
        )
        page.wait_for_timeout(800)
        first = min(plot_boxes(page), key=lambda b: (b["y"], b["x"]))
        assert first["width"] > width_with_sidebar + 100
        assert scroll_width(page) <= 1366
    finally:
        ctx.close()


def test_projector_two_plots_per_row_above_the_fold_at_1920(browser, explorer_url):
    ctx = browser.new_context(viewport={"width": 1920, "height": 1080})
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene=homogeneous&projector=true")
        assert projector_on(page)
        page.wait_for_timeout(500)
        plots = plot_boxes(page)
        assert len(plots) >= 4
        rows = Counter(round(b["y"]) for b in plots)
        assert max(rows.values()) == 2, rows  # two per row, not three
        first = min(plots, key=lambda b: (b["y"], b["x"]))
        assert first["y"] + first["height"] <= 1080, first
        assert first["width"] >= 0.4 * (1920 - 420)  # half of the main area, not a strip
        sizes = page.evaluate(FONT_SIZES_JS)
        assert sizes["prose"] >= 1.4 * 14.72 - 0.01 and sizes["label"] >= 1.4 * 12 - 0.01
        assert scroll_width(page) <= 1920
    finally:
        ctx.close()


def test_phone_every_scene_full_width_without_horizontal_scroll(browser, explorer_url):
    ctx = browser.new_context(**PHONE)
    page = ctx.new_page()
    try:
        goto(page, f"{explorer_url}?scene=flux")
        width = 390
        assert page.evaluate("() => window.innerWidth") == width  # the viewport meta tag
        content = page.evaluate(
            "() => document.querySelector('meta[name=viewport]')?.getAttribute('content')"
        )
        assert content == "width=device-width, initial-scale=1"
        side = boxes(page, "#sidebar")
        assert not side or side[0]["width"] < 5  # phones open on the plots
        tabs = page.locator(".bk-tab")
        assert tabs.count() == len(SCENES)
        for i, spec in enumerate(SCENES):
            if i:
                tabs.nth(i).click()
            expect(tabs.nth(i), spec.slug).to_have_class(ACTIVE, timeout=90000)
            wait_for_plots(page, 90000)
            plots = plot_boxes(page)
            assert plots, spec.slug
            main = max(plots, key=lambda b: b["width"])
            assert main["width"] >= 0.9 * width, (spec.slug, main)
            assert main["x"] >= -1 and main["x"] + main["width"] <= width + 1, (spec.slug, main)
            assert not sideways(page), spec.slug
            past = outside(page)
            gap = KNOWN_PHONE_GAPS.get(spec.slug)
            assert all(gap.match(p) for p in past) if gap else not past, (spec.slug, past)
        # ☰ opens the controls above the plots, at full width
        page.locator("#sidebar-toggle").click()
        page.wait_for_function(
            "() => document.querySelector('#sidebar').getBoundingClientRect().width > 300",
            timeout=20000,
        )
        assert boxes(page, "#sidebar")[0]["width"] >= 0.9 * width
        assert not sideways(page)
        assert not outside(page), outside(page)
    finally:
        ctx.close()
