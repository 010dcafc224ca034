"""Headless tests of the flux scene, the shell and the scene registry.

The flux scene's special points are checked against the closed forms of part 2 ((3.5),
(3.8), (3.9)) and the chord properties of fig. 3b (tangency, checked with an independent
finite-difference slope); the velocity curves against (3.1) limits.
"""

from __future__ import annotations

import html

import numpy as np
import pytest

from app.controls import URL_PARAMETERS, Controls
from app.figures import PALETTE, style_figures
from app.plots import columns_to_csv, contour_lines, densify
from app.scenes import SCENES, SceneSpec, scene_spec
from app.scenes.flux import FluxScene
from app.shell import Explorer

MINE = ("flux", "homogeneous", "graded")


def cubic(g: float):
    from scipy import optimize

    res = optimize.minimize_scalar(
        lambda p: -p * (1 - p) * (1 - g * p),
        bounds=(0, 1),
        method="bounded",
        options={"xatol": 1e-12},
    )
    A = 0.25 / (-res.fun)
    return (lambda p: A * p * (1 - p) * (1 - g * p)), A


@pytest.fixture
def flux_scene():
    s = FluxScene(Controls())
    s.activate()
    return s


@pytest.mark.parametrize("g", [0.55, 0.65, 0.9, 1.0])
def test_special_points_closed_forms(flux_scene, g):
    flux_scene.controls.param.update(family="cubic", gamma=g)
    d = flux_scene.src_pts.data
    pts = dict(zip(d["name"], d["phi"], strict=True))
    assert pts["φ_inf"] == pytest.approx((1 + g) / (3 * g), rel=1e-12)  # (3.5)
    assert pts["φ_C"] == pytest.approx(1 / (2 * g), rel=1e-12)  # (3.8)
    assert pts["φ_D"] == pytest.approx((1 - g) / g, abs=1e-12)  # (3.9)
    F, _ = cubic(g)
    h = 1e-6
    assert float(F(pts["φ_max"] + h) - F(pts["φ_max"] - h)) / (2 * h) == pytest.approx(0, abs=1e-6)
    # the chord 1–φ_C is tangent to F at φ_C, the chord φ_D–1 at φ = 1 (fig. 3b)
    ch = flux_scene.src_chords.data
    by = dict(zip(ch["name"], zip(ch["xs"], ch["ys"], strict=True), strict=True))
    (x0, x1), (y0, y1) = by["1–φ_C (tangent at φ_C)"]
    slope = (y1 - y0) / (x1 - x0)
    pc = 1 / (2 * g)
    assert slope == pytest.approx(-(F(pc + h) - F(pc - h)) / (2 * h), rel=1e-6, abs=1e-9)
    (x0, x1), (y0, y1) = by["φ_D–1 (tangent at 1)"]
    assert (y1 - y0) / (x1 - x0) == pytest.approx(
        -(F(1.0 + h) - F(1.0 - h)) / (2 * h), rel=1e-6, abs=1e-9
    )


def test_convex_flux_has_no_semi_shock_points(flux_scene):
    flux_scene.controls.param.update(family="cubic", gamma=0.35)
    assert flux_scene.src_pts.data["name"] == ["φ_max"]
    assert not flux_scene.span_inf.visible


def test_velocity_curves(flux_scene):
    g, Sr = 0.9, 1.0
    flux_scene.controls.param.update(family="cubic", gamma=g, Sr=Sr)
    d = flux_scene.src_w.data
    F, A = cubic(g)
    phi = np.asarray(d["phi"])
    i = (phi > 0.01) & (phi < 0.99)
    np.testing.assert_allclose(np.asarray(d["wl"])[i], Sr * F(phi[i]) / (1 - phi[i]), rtol=1e-9)
    np.testing.assert_allclose(np.asarray(d["ws"])[i], Sr * F(phi[i]) / phi[i], rtol=1e-9)
    # the maximum large-particle speed sits at φ_C = 1/2γ (fig. 4, part 2)
    assert flux_scene.src_wmax.data["phi"][0] == pytest.approx(1 / (2 * g), abs=2.5e-3)
    assert d["ws"][0] == pytest.approx(Sr * A, rel=1e-6)  # |w^s(0)| = S_r F′(0) = S_r A_γ


def test_probe_chords_and_image_point(flux_scene):
    g = 0.9
    flux_scene.controls.param.update(family="cubic", gamma=g)
    flux_scene.probe = 0.9
    names = flux_scene.src_chords.data["name"]
    assert "φ–φ° (semi-shock)" in names
    i = names.index("φ–φ° (semi-shock)")
    img = flux_scene.src_chords.data["xs"][i][0]
    assert img == pytest.approx(0.5 * ((1 + g) / g - 0.9), rel=1e-9)  # (3.7)
    p = flux_scene.src_probe_chords.data
    assert [list(x) for x in p["xs"]] == [[0.0, 0.9], [0.9, 1.0]]


@pytest.mark.parametrize("family", ["cubic", "quadratic", "quartic", "tunuguntla"])
def test_every_flux_family_draws(flux_scene, family):
    flux_scene.controls.family = family
    assert not flux_scene.alert.visible
    F = np.asarray(flux_scene.src_F.data["F"])
    assert F.max() == pytest.approx(0.25, abs=1e-6)  # normalised, part 2 §3


def test_flux_bad_gamma(flux_scene):
    flux_scene.controls.gamma = 1.7
    assert (
        flux_scene.alert.visible
        and "gamma" in flux_scene.alert.object
        and "[0, 1]" in html.unescape(flux_scene.alert.object)  # shown escaped (app.safe)
    )
    flux_scene.controls.gamma = 0.5
    assert not flux_scene.alert.visible


def test_flux_presets(flux_scene):
    for label in flux_scene.presets:
        flux_scene.apply_preset(label)
        assert not flux_scene.alert.visible
    # the last preset (part 4 fig. 7b) puts the probe at φ_R = φ_max of γ = 0.9
    from scipy import optimize

    res = optimize.minimize_scalar(
        lambda p: -p * (1 - p) * (1 - 0.9 * p), bounds=(0, 1), method="bounded"
    )
    assert flux_scene.probe == pytest.approx(res.x, abs=1e-4)


def test_projector_and_svg_in_place(flux_scene):
    figs = list(flux_scene.figures)
    w0 = flux_scene.fig_F.renderers[1].glyph.line_width
    flux_scene.controls.param.update(projector=True, svg=True)
    assert all(f.output_backend == "svg" for f in flux_scene.figures)
    assert flux_scene.fig_F.renderers[1].glyph.line_width > w0
    assert flux_scene.fig_F.title.text_font_size != "13pt"
    flux_scene.controls.param.update(projector=False, svg=False)
    assert flux_scene.fig_F.renderers[1].glyph.line_width == w0
    assert all(a is b for a, b in zip(flux_scene.figures, figs, strict=True))
    style_figures([])  # no figures: no error


# -- registry and shell ------------------------------------------------------------------


def test_registry_entries_load():
    slugs = [s.slug for s in SCENES]
    assert len(set(slugs)) == len(slugs)
    assert set(MINE) <= set(slugs)
    for spec in SCENES:
        assert callable(spec.load()), spec.slug
    with pytest.raises(ValueError, match="scene must be one of"):
        scene_spec("nope")


def test_explorer_builds_scenes_lazily():
    specs = [s for s in SCENES if s.slug in MINE]
    ex = Explorer(specs=specs)
    assert list(ex.scenes) == ["flux"]
    assert ex.scenes["flux"].active
    ex.tabs.active = 1
    assert set(ex.scenes) == {"flux", "homogeneous"}
    assert not ex.scenes["flux"].active and ex.scenes["homogeneous"].active
    assert ex.scene == "homogeneous"
    # shared controls: γ set in one scene is seen by the others
    ex.controls.gamma = 0.65
    assert ex.scenes["flux"].controls is ex.scenes["homogeneous"].controls
    ex.scene = "graded"
    assert ex.tabs.active == 2 and ex.scenes["graded"].active
    assert ex.scenes["graded"].src_marker.data["gamma"] == [0.65]
    # the flux scene was hidden: it did not compute, and refreshes when shown
    n = ex.scenes["flux"].n_updates
    ex.controls.gamma = 0.7
    assert ex.scenes["flux"].n_updates == n
    ex.tabs.active = 0
    assert ex.scenes["flux"].n_updates == n + 1
    assert ex.template() is not None


def test_broken_scene_shows_error_in_its_tab():
    specs = [scene_spec("flux"), SceneSpec("broken", "Broken", "app.scenes.does_not_exist:Nope")]
    ex = Explorer(specs=specs)
    ex.tabs.active = 1
    assert "broken" in ex.failed
    assert "could not be loaded" in ex._holders["broken"].objects[0].object
    ex.tabs.active = 0
    assert ex.scenes["flux"].active


def test_bad_url_values_are_reported_one_by_one():
    ex = Explorer(specs=[scene_spec("flux")])
    bad = ex.apply_url_values(ex.controls, {"gamma": "abc", "phi0": 0.3})
    assert ex.controls.phi0 == 0.3  # the good value is applied
    assert len(bad) == 1 and "gamma" in bad[0]
    assert ex.url_alert.visible and "gamma" in ex.url_alert.object


def test_controls_url_parameters():
    c = Controls()
    for p in URL_PARAMETERS:
        assert p in c.param


# -- pure plotting helpers -----------------------------------------------------------------


def test_densify_and_contours():
    x, y = densify(np.array([0.0, 1.0]), np.array([0.0, 2.0]), 11)
    np.testing.assert_allclose(x, np.linspace(0, 1, 11))
    np.testing.assert_allclose(y, np.linspace(0, 2, 11))
    xs = np.linspace(0, 1, 51)
    zs = np.linspace(0, 1, 21)
    c = contour_lines(xs, zs, np.broadcast_to(xs, (21, 51)).copy(), levels=(0.5,))
    assert len(c["xs"]) == 1
    np.testing.assert_allclose(c["xs"][0], 0.5, atol=1e-12)


def test_csv_writer_quotes_and_header():
    text = columns_to_csv({"a": [1.0, 2.5], "name": ["x, y", "z"]}, header="two\nlines")
    lines = text.splitlines()
    assert lines[:2] == ["# two", "# lines"]
    assert lines[2] == "a,name"
    assert lines[3] == '1,"x, y"'
    assert len(PALETTE) == 256 and PALETTE[0] == "#ffffff"


def test_url_round_trip_and_rejection():
    """The URL side of the controls: parsed by the declarations, written back rounded."""
    ex = Explorer(specs=[scene_spec("flux")])
    ex.controls.gamma = 0.42  # outside a server the query follows at once
    assert "gamma=0.42" in ex.url.search
    bad = ex.apply_url_values(ex.controls, {"gamma": "abc", "phi0": "0.3"})
    assert ex.controls.phi0 == 0.3 and ex.controls.gamma == 0.42
    assert len(bad) == 1 and "gamma" in bad[0]
    fresh = Explorer(specs=[scene_spec("flux")], query=ex.url.search)
    assert (fresh.controls.gamma, fresh.controls.phi0) == (0.42, 0.3)


def test_set_data_skips_equal_content_only():
    from bokeh.models import ColumnDataSource

    from app.figures import set_data

    src = ColumnDataSource({"xs": [np.array([0.0, 1.0])], "ys": [np.array([2.0, 3.0])]})
    assert not set_data(src, {"xs": [np.array([0.0, 1.0])], "ys": [np.array([2.0, 3.0])]})
    # a change anywhere (values, lengths, keys, ragged lines) is sent
    assert set_data(src, {"xs": [np.array([0.0, 1.0])], "ys": [np.array([2.0, 3.5])]})
    assert list(src.data["ys"][0]) == [2.0, 3.5]
    assert set_data(src, {"xs": [np.array([0.0, 1.0, 2.0])], "ys": [np.array([2.0, 3.5, 4.0])]})
    assert set_data(
        src, {"xs": [np.zeros(2), np.zeros(3)], "ys": [np.zeros(2), np.zeros(3)], "k": [1, 2]}
    )
    assert len(src.data["xs"]) == 2 and len(src.data["xs"][1]) == 3
    img = ColumnDataSource({"image": [np.zeros((2, 2))]})
    assert set_data(img, {"image": [np.ones((2, 2))]})
    assert not set_data(img, {"image": [np.ones((2, 2))]})
