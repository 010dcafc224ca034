"""Headless tests of the explorer's page: lecture path, export bar, page bridge, template.

The lecture steps must name scenes of the registry and presets of those scenes (the
presets reproduce figures of Gajjar & Gray 2014 and Gajjar et al. 2016); applying a step
must show that scene and set exactly that preset's values.
"""

from __future__ import annotations

import csv
import io
import re

import numpy as np
import panel as pn
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.export import ExportBar, figure_csv, figure_label, slug
from app.figures import figure_grid, make_figure
from app.lecture import STEPS, Lecture, parse_step
from app.page import KEY_STEPS, PageBridge
from app.scenes import SCENES, scene_spec
from app.shell import META_VIEWPORT, Explorer
from app.theme_css import PAGE_CSS, PROJECTOR_CLASS, PROJECTOR_SCALE, TABS_CSS, ExplorerDesign

SLUGS = [s.slug for s in SCENES]


def test_lecture_follows_the_thesis_order():
    # flux → homogeneous → graded → breaking waves → particle paths → shear box → cone
    assert [s.slug for s in STEPS] == [
        "flux",
        "homogeneous",
        "graded",
        "breaking",
        "breaking",
        "shearbox",
        "cone",
    ]


@pytest.mark.parametrize("k", range(1, len(STEPS) + 1))
def test_every_step_names_a_scene_and_one_of_its_presets(k):
    step = STEPS[k - 1]
    assert step.slug in SLUGS
    cls = scene_spec(step.slug).load()
    assert step.preset in cls.presets, (step.slug, step.preset, list(cls.presets))


@pytest.mark.parametrize("k", range(1, len(STEPS) + 1))
def test_every_narrative_is_short_static_and_cites_equations(k):
    text = STEPS[k - 1].text
    sentences = [s for s in re.split(r"(?<=[.!?])\s+(?=[A-Z])", text.strip()) if s]
    assert 2 <= len(sentences) <= 4, sentences
    assert re.search(r"\(\d\.\d{1,2}\)", text), "no equation number of the thesis"
    assert re.search(r"part [2-5]", text), "the part whose numbering is used"
    assert "{" not in text and not re.search(r"<[A-Za-z/!]", text)  # no templating, no HTML


@pytest.fixture(scope="module")
def explorer():
    return Explorer()


@pytest.mark.parametrize("k", range(1, len(STEPS) + 1))
def test_applying_a_step_shows_its_scene_and_sets_its_preset(explorer, k):
    lec = Lecture(explorer)
    # start from other values, so that the preset really has to move them
    lec.go(k % len(STEPS) + 1)
    lec.go(k)
    step = STEPS[k - 1]
    assert explorer.scene == step.slug
    assert explorer.tabs.active == SLUGS.index(step.slug)
    scene = explorer.scenes[step.slug]
    assert scene.active and not scene.alert.visible
    preset = scene_spec(step.slug).load().presets[step.preset]
    for name, value in preset.items():
        # a scene's own parameter takes the preset's value (docs/url.md: one source of truth)
        owner = scene if name in scene.param else explorer.controls
        assert getattr(owner, name) == pytest.approx(value), name
    assert scene.preset.value == step.preset
    assert lec.panel.visible and lec.step == k
    assert f"step {k} of {len(STEPS)}" in lec.heading.object
    assert lec.narrative.object == step.text
    assert lec.back.disabled == (k == 1) and lec.next.disabled == (k == len(STEPS))


def test_buttons_step_and_clip_and_end(explorer):
    lec = Lecture(explorer)
    lec.go(1)
    lec.back.clicks += 1  # already at the first step
    assert lec.step == 1
    lec.next.clicks += 1
    assert lec.step == 2 and explorer.scene == STEPS[1].slug
    lec.go(99)
    assert lec.step == len(STEPS)
    lec.end.clicks += 1
    assert lec.step == 0 and not lec.panel.visible
    lec.start.clicks += 1
    assert lec.step == 1 and lec.panel.visible


@pytest.mark.parametrize("k", range(1, len(STEPS) + 1))
def test_parse_step_accepts_integers_in_range(k):
    assert parse_step(str(k)) == k
    assert parse_step(f" {k} ") == k
    assert parse_step([str(k).encode()]) == k
    assert parse_step(k) == k


@pytest.mark.parametrize(
    "raw",
    ["0", str(len(STEPS) + 1), "-1", "+2", "2.0", "1e0", "two", "", " ", "0x2", "２", "2;3",
     None, True, [], [b"1", b"2"], 1.0, {"a": 1}],
)  # fmt: skip
def test_parse_step_ignores_anything_else(raw):
    assert parse_step(raw) is None


@settings(max_examples=60, deadline=None, database=None)
@given(st.text(max_size=8))
def test_parse_step_is_a_range_check_of_plain_digits(text):
    k = parse_step(text)
    plain = text.strip()
    expected = (
        int(plain)
        if plain.isascii() and plain.isdigit() and len(plain) <= 3 and 1 <= int(plain) <= len(STEPS)
        else None
    )
    assert k == expected


def test_page_bridge_reports_only_valid_key_messages():
    got: list[int] = []
    bridge = PageBridge()
    bridge.on_step(got.append)
    for msg in ({"step": 1}, {"step": -1}, {"step": 2}, {"step": True}, {"step": "1"}, [1], None):
        bridge._handle_msg(msg)
    assert got == [1, -1]
    assert set(KEY_STEPS.values()) == {1, -1} and "ArrowRight" in KEY_STEPS


def test_arrow_key_message_steps_the_lecture_only_while_it_runs(explorer):
    bridge = PageBridge()
    lec = Lecture(explorer, bridge)
    bridge._handle_msg({"step": 1})  # lecture off: nothing happens
    assert lec.step == 0 and not bridge.keys
    lec.go(2)
    assert bridge.keys
    bridge._handle_msg({"step": 1})
    assert lec.step == 3 and explorer.scene == STEPS[2].slug
    lec.stop()
    assert not bridge.keys


def test_export_bar_has_png_and_svg_for_every_plot_of_the_scene(explorer):
    explorer.template()  # the page bridge, which downloads what the bar asks for
    bar = ExportBar(explorer)
    for slug_ in ("flux", "homogeneous"):
        explorer.show(slug_)
        figs = explorer.scenes[slug_].figures
        assert figs
        rows = bar.rows.objects
        assert len(rows) == len(figs)
        for i, (row, fig) in enumerate(zip(rows, figs, strict=True)):
            png, svg, data = row.objects[1].objects
            text = [getattr(b, "label", None) or b.name for b in (png, svg, data)]
            assert text == ["PNG", "SVG", "CSV"]
            assert data.filename == f"segcore-{slug_}-{i + 1}.csv"
            for b, kind in ((png, "png"), (svg, "svg")):
                before = list(explorer.bridge.export_request)
                b.clicks += 1  # a click: the figures are brought up to date, then the page asks
                req = explorer.bridge.export_request
                assert req != before
                assert req[:3] == [fig.id, kind, f"segcore-{slug_}-{i + 1}.{kind}"]


def test_export_labels_are_escaped_and_names_are_safe():
    fig = make_figure("<b>x</b> & φ", "x", "y")
    assert figure_label(fig, 0) == "1. <b>x</b> & φ"
    assert slug("<script>alert(1)</script> φ") == "script-alert-1-script"
    assert slug("φφ") == "plot"


def test_template_has_viewport_design_css_and_wrapping_tabs():
    ex = Explorer()
    tmpl = ex.template()
    assert tmpl.meta_viewport == META_VIEWPORT == "width=device-width, initial-scale=1"
    assert tmpl.design is ExplorerDesign
    assert PAGE_CSS in tmpl.config.raw_css
    assert TABS_CSS in ex.tabs.stylesheets
    assert f"html.{PROJECTOR_CLASS}" in PAGE_CSS and f"{16 * PROJECTOR_SCALE:.1f}px" in PAGE_CSS
    assert PROJECTOR_SCALE >= 1.4
    assert ex.bridge.projector is False
    ex.controls.projector = True
    assert ex.bridge.projector is True
    assert ex.lecture.start in tmpl.sidebar.objects and ex.export_bar.card in tmpl.sidebar.objects


def test_figure_grid_reads_the_projector_variables():
    plots = figure_grid([make_figure("a", "x", "y"), make_figure("b", "x", "y")])
    prose = figure_grid([pn.pane.Markdown("text")])
    assert "var(--segcore-grid-min" in plots.stylesheets[0]
    assert "var(--segcore-plot-order" in plots.stylesheets[0]
    assert "--segcore-plot-order" not in prose.stylesheets[0]


def _csv(text):
    lines = text.splitlines()
    header = [x[2:] for x in lines if x.startswith("# ")]
    body = [x for x in lines if not x.startswith("#")]
    return header, list(csv.DictReader(io.StringIO("\n".join(body))))


def test_plot_csv_of_the_flux_curve_is_the_cubic_flux(explorer):
    explorer.show("flux")
    explorer.controls.param.update(family="cubic", gamma=0.9)
    scene = explorer.scenes["flux"]
    bar = ExportBar(explorer)
    header, rows = _csv(figure_csv(scene.figures[0], bar.header("flux", scene, "F")))
    assert "scene flux" in header[0] and "gamma = 0.9" in header[1]
    pts = [(float(r["phi"]), float(r["F"])) for r in rows if r.get("phi") and r.get("F")]
    assert len(pts) > 100
    # part 2, (3.4): F = A φ(1 − φ)(1 − γφ), A such that max F = 1/4 (independent grid)
    grid = np.linspace(0.0, 1.0, 200001)
    g = 0.9
    a = 0.25 / np.max(grid * (1 - grid) * (1 - g * grid))
    phi, F = np.array(pts).T
    np.testing.assert_allclose(F, a * phi * (1 - phi) * (1 - g * phi), atol=1e-9)


def test_plot_csv_unpacks_the_packed_feature_lines(explorer):
    explorer.show("homogeneous")
    scene = explorer.scenes["homogeneous"]
    layers = [la for la in getattr(scene, "line_layers", ()) if hasattr(la, "lines_by_kind")]
    assert layers
    layer = layers[0]
    fig = next(f for f in scene.figures if layer.renderer in f.renderers)
    _, rows = _csv(figure_csv(fig))
    i = fig.renderers.index(layer.renderer)
    mine = [
        (float(r["xs"]), float(r["ys"]))
        for r in rows
        if r["layer"].startswith(f"{i + 1}:") and r["xs"] != ""  # "": the NaN between lines
    ]
    theirs = [
        (float(x), float(y))
        for lines in layer.lines_by_kind().values()
        for xs, ys in zip(lines["xs"], lines["ys"], strict=True)
        for x, y in zip(xs, ys, strict=True)
    ]
    assert len(theirs) > 10
    assert len(mine) == len(theirs)
    assert np.array(sorted(mine)) == pytest.approx(np.array(sorted(theirs)), rel=1e-8, abs=1e-12)
