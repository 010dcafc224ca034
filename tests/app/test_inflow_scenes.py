"""Headless tests of the homogeneous and normally graded scenes: the plotted data.

Reference values come from outside the app: the closed forms of part 2 ((3.5), (3.9),
(5.14), (6.3), (6.4), (6.13), (6.28)–(6.29)) evaluated here with an independently computed
normalisation A_γ (a numerical maximum of φ(1−φ)(1−γφ)), the numbers quoted in the paper
(z_A = 0.676 for ψ_A = 0.5 on the Bagnold profile; γ ≈ 0.46 from the ratio 1.86), and
invariants of the plotted data.
"""

from __future__ import annotations

import html
import io

import numpy as np
import panel as pn
import pytest
from scipy import optimize

from app.controls import Controls
from app.scenes.cache import MAXSIZE
from app.scenes.graded import GradedScene
from app.scenes.homogeneous import HomogeneousScene
from app.scenes.inflow_common import cached_solution
from tests.app.fakes import FakeServerDoc


def A_gamma(g: float) -> float:
    """1/(4 max F̃) with F̃ = φ(1−φ)(1−γφ), by numerical maximisation (not (3.5) of part 3)."""
    res = optimize.minimize_scalar(
        lambda p: -p * (1 - p) * (1 - g * p),
        bounds=(0, 1),
        method="bounded",
        options={"xatol": 1e-12},
    )
    return 0.25 / (-res.fun)


def expected_homogeneous(g: float, p0: float, Sr: float) -> tuple[str, float]:
    """Structure from fig. 8 and ξ_F from (5.14), part 2."""
    A = A_gamma(g)
    if g <= 0.5:
        return "three-shock", 1.0 / (Sr * A * (1 - g * p0))
    pD, pinf = (1 - g) / g, (1 + g) / (3 * g)  # (3.9), (3.5)
    if p0 <= pD:
        s = "three-shock"
    elif p0 < pinf:
        s = "semi-shock-fan"
    else:
        s = "fan"
    xi_F = 1.0 / (Sr * A * (1 - g * p0)) if p0 <= pD else p0 / (Sr * A * (1 - g))
    return s, xi_F


@pytest.fixture
def hom():
    s = HomogeneousScene(Controls())
    s.activate()
    return s


@pytest.fixture
def grd():
    s = GradedScene(Controls())
    s.activate()
    return s


@pytest.mark.parametrize(
    ("g", "p0", "Sr"),
    [
        (0.9, 0.08, 0.5),
        (0.9, 0.5, 0.5),
        (0.9, 0.8, 0.5),
        (0.35, 0.3, 1.0),
        (0.65, 0.7, 0.5),
        (0.0, 0.4, 2.0),
    ],
)
def test_homogeneous_structure_label_and_xiF_marker(hom, g, p0, Sr):
    hom.controls.param.update(gamma=g, phi0=p0, Sr=Sr)
    assert not hom.alert.visible
    structure, xi_F = expected_homogeneous(g, p0, Sr)
    assert f'structure = "{structure}"' in hom.structure_md.object
    d = hom.src_now.data
    assert d["phi0"] == [p0]
    assert d["xi"][0] == pytest.approx(xi_F, rel=1e-9)
    # point F drawn in the (ξ, ψ) diagram at (ξ_F, ψ_F = φ₀) (5.4b)
    pts = hom.pts_xi.source.data
    i = list(pts["label"]).index("F")
    assert pts["x"][i] == pytest.approx(xi_F, rel=1e-9)
    assert pts["y"][i] == pytest.approx(p0, abs=1e-12)


def test_homogeneous_phase_marker_and_curves(hom):
    hom.controls.param.update(gamma=0.8, phi0=0.3)
    assert hom.src_marker.data == {"gamma": [0.8], "phi0": [0.3]}
    d = hom.src_phase.data
    g = np.asarray(d["gamma"])
    nc = g > 0.5
    np.testing.assert_allclose(np.asarray(d["phi_D"])[nc], (1 - g[nc]) / g[nc], rtol=1e-12)
    np.testing.assert_allclose(np.asarray(d["phi_inf"])[nc], (1 + g[nc]) / (3 * g[nc]), rtol=1e-12)


def test_xiF_reference_curves_match_5_14(hom):
    hom.controls.param.update(Sr=0.5)
    for g, src in hom.src_ref.items():
        p = np.asarray(src.data["phi0"])
        xf = np.asarray(src.data["xi_F"])
        exp = np.array(
            [expected_homogeneous(g, float(v), 0.5)[1] if g < 1 else np.nan for v in p[1:-1]]
        )
        np.testing.assert_allclose(xf[1:-1], exp, rtol=1e-8)


def test_physical_field_changes_with_gamma_in_place(hom):
    figs = list(hom.figures)
    src = hom.field_xz.source
    csrc = hom.feat_xz.source  # iso-lines are packed with the features
    ranges = (hom.fig_xz.x_range, hom.fig_xz.y_range)
    hom.controls.gamma = 0.35
    img1 = np.array(src.data["image"][0])
    c1 = [np.array(x) for x in hom.feat_xz.lines_by_kind()["iso-line"]["xs"]]
    hom.controls.gamma = 0.9
    img2 = np.array(src.data["image"][0])
    c2 = [np.array(x) for x in hom.feat_xz.lines_by_kind()["iso-line"]["xs"]]
    assert len(c1) > 3 and len(c2) > 3
    assert img1.shape == img2.shape
    assert np.abs(img1 - img2).max() > 0.1
    assert len(c1) != len(c2) or any(
        a.shape != b.shape or np.abs(a - b).max() > 1e-6 for a, b in zip(c1, c2, strict=True)
    )
    # same figure, source and range objects: updated in place, zoom kept
    assert hom.figures == figs and all(a is b for a, b in zip(hom.figures, figs, strict=True))
    assert hom.field_xz.source is src and hom.feat_xz.source is csrc
    assert (hom.fig_xz.x_range, hom.fig_xz.y_range) == ranges


def test_physical_field_is_the_exact_solution(hom):
    """The heat map equals φ(x, ψ(z)) of segcore at the raster nodes, 0 ≤ φ ≤ 1."""
    from segcore.profiles import BagnoldProfile

    hom.controls.param.update(gamma=0.9, phi0=0.5, Sr=0.5, profile="bagnold")
    from app.figures import colour_codes

    d = hom.field_xz.source.data
    img = np.asarray(hom.field_xz.values)  # the raster as computed
    sent = np.asarray(d["image"][0])  # what the browser colours: the palette index
    assert sent.dtype == np.uint8 and sent.shape == img.shape
    np.testing.assert_array_equal(sent, colour_codes(img))
    assert img.min() >= 0.0 and img.max() <= 1.0
    sol = hom.solution()
    nz, nx = img.shape
    x = np.linspace(sol.domain[0], sol.domain[1], nx)
    z = np.linspace(0, 1, nz)
    prof = BagnoldProfile()
    ref = sol.phi(x[None, :], prof.psi(z)[:, None])
    assert img.dtype == np.float32  # sent to the browser in single precision
    np.testing.assert_allclose(img, ref, atol=1e-7)  # float32 rounding of φ ∈ [0, 1]
    # mass: ∫φ dψ at the outflow equals φ₀ (the Bagnold map's Jacobian is u(z))
    col = img[:, -1]
    u = prof.u(z)
    trapezoid = getattr(np, "trapezoid", None) or np.trapz  # noqa: NPY201  (numpy < 2)
    mass = trapezoid(col * u, z)
    assert mass == pytest.approx(0.5, abs=2e-2)


def test_lines_styled_by_kind(hom):
    hom.controls.param.update(gamma=0.9, phi0=0.5, Sr=0.5)
    by_kind = hom.feat_xi.lines_by_kind()
    names = {k: list(v["name"]) for k, v in by_kind.items()}
    assert "AE" in names["semi-shock"]
    assert "EF" in names["shock"]
    assert "AF" in names["fan-edge"]
    assert len(by_kind["characteristic"]["xs"]) > 5
    d = hom.feat_xi.source.data
    style = {
        k: (list(dash), w)
        for k, dash, w in zip(d["kind"], d["line_dash"], d["line_width"], strict=True)
    }
    assert style["semi-shock"][0] == [6, 4, 2, 4]  # thick dash-dot, as in the paper
    assert style["fan-edge"][0] == [6, 4]  # thick dashed
    assert style["shock"][0] == []  # thick solid
    assert style["shock"][1] > style["characteristic"][1]
    # the projector mode thickens the lines in place
    src = hom.feat_xi.source
    hom.controls.projector = True
    assert hom.feat_xi.source is src
    assert max(src.data["line_width"]) == pytest.approx(1.35 * style["shock"][1])
    hom.controls.projector = False


def test_bad_input_shows_alert_and_keeps_plots(hom):
    before = np.array(hom.field_xz.source.data["image"][0])
    hom.controls.phi0 = 1.5
    assert hom.alert.visible
    assert "phi0" in hom.alert.object and "[0, 1]" in html.unescape(hom.alert.object)
    np.testing.assert_array_equal(hom.field_xz.source.data["image"][0], before)
    hom.controls.phi0 = 0.5
    assert not hom.alert.visible
    hom.controls.Sr = -1.0
    assert hom.alert.visible and "Sr" in hom.alert.object
    hom.controls.Sr = 0.5
    hom.controls.param.update(profile="linear", alpha=1.2)
    assert hom.alert.visible and "alpha" in hom.alert.object.lower()
    hom.controls.alpha = 0.5
    assert not hom.alert.visible


def test_tap_sets_the_point(hom):
    class Ev:
        x, y = 0.62, 0.41

    hom._on_tap(Ev())
    assert (hom.controls.gamma, hom.controls.phi0) == (0.62, 0.41)
    assert hom.src_marker.data == {"gamma": [0.62], "phi0": [0.41]}


def test_tap_sets_the_point_of_the_graded_diagram(grd):
    class Ev:
        x, y = 1.7, 0.25  # outside the square: clipped to γ = 1

    grd._on_tap(Ev())
    assert (grd.controls.gamma, grd.controls.psiA) == (1.0, 0.25)
    assert grd.src_marker.data == {"gamma": [1.0], "psiA": [0.25]}


def test_only_visible_scene_computes():
    c = Controls()
    s = HomogeneousScene(c)
    s.activate()
    n = s.n_updates
    s.deactivate()
    c.phi0 = 0.3
    c.gamma = 0.7
    assert s.n_updates == n
    assert {"phi0", "gamma"} <= s.stale
    s.activate()
    assert s.n_updates == n + 1
    assert s.src_marker.data == {"gamma": [0.7], "phi0": [0.3]}


def test_cache_is_bounded(hom):
    info = cached_solution.cache_info()
    assert info.maxsize == MAXSIZE
    for v in np.linspace(0.01, 0.99, MAXSIZE + 20):
        hom.controls.phi0 = float(v)
    assert cached_solution.cache_info().currsize <= MAXSIZE


def test_presets_reproduce_fig7(hom):
    expected = {
        "Fig. 7a": "three-shock",
        "Fig. 7b": "semi-shock-fan",
        "Fig. 7c: γ = 0.9, φ₀ = 0.65": "semi-shock-fan",  # 0.65 < φ_inf = 0.704 at γ = 0.9
        "Fig. 7c structure": "fan",
    }
    for label in hom.presets:
        hom.apply_preset(label)
        assert not hom.alert.visible, label
        for key, st in expected.items():
            if label.startswith(key):
                assert f'structure = "{st}"' in hom.structure_md.object, label
                assert hom.controls.gamma == 0.9 and hom.controls.Sr == 0.5


def test_csv_downloads(hom):
    hom.controls.param.update(gamma=0.9, phi0=0.5, Sr=0.5, profile="bagnold")
    for w in hom.downloads.objects:
        text = w.callback().getvalue()
        body = [ln for ln in text.splitlines() if not ln.startswith("#")]
        assert len(body) > 2, w.filename
    field = hom.downloads.objects[1].callback().getvalue()
    data = np.genfromtxt(io.StringIO(field), delimiter=",", skip_header=1, names=True)
    assert set(data.dtype.names) == {"x", "z", "phi"}
    assert data["phi"].min() >= 0 and data["phi"].max() <= 1


# -- normally graded ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("g", "pa", "Sr"), [(0.35, 0.5, 0.5), (0.65, 0.5, 0.5), (0.9, 0.5, 0.5), (0.8, 0.3, 1.0)]
)
def test_graded_points_B_C_and_ratio(grd, g, pa, Sr):
    grd.controls.param.update(gamma=g, psiA=pa, Sr=Sr)
    assert not grd.alert.visible
    A = A_gamma(g)
    xi_B = pa / (Sr * A)  # (6.3)
    xi_C = (
        (1 - pa) / (Sr * A * (1 - g)) if g <= 0.5 else 4 * g * (1 - pa) / (Sr * A)
    )  # (6.4), (6.13)
    pts = grd.pts_xi.source.data
    lab = list(pts["label"])
    assert pts["x"][lab.index("B")] == pytest.approx(xi_B, rel=1e-9)
    assert pts["y"][lab.index("B")] == pytest.approx(0.0, abs=1e-12)
    assert pts["x"][lab.index("C")] == pytest.approx(xi_C, rel=1e-9)
    assert pts["y"][lab.index("C")] == pytest.approx(1.0, abs=1e-12)
    ratio = (1 / (1 - g) if g <= 0.5 else 4 * g) * (1 - pa) / pa  # (6.28), (6.29)
    assert grd.src_ratio_now.data["ratio"][0] == pytest.approx(ratio, rel=1e-9)
    r = grd.src_ratio.data
    gg = np.asarray(r["gamma"])
    exp = np.where(gg <= 0.5, 1 / (1 - np.minimum(gg, 0.5)), 4 * gg) * (1 - pa) / pa
    np.testing.assert_allclose(np.asarray(r["ratio"]), exp, rtol=1e-9)


def test_graded_structures_follow_fig11(grd):
    for g, st in ((0.35, "convex"), (0.65, "nonconvex-shock"), (0.9, "nonconvex-semi-shock")):
        grd.controls.param.update(gamma=g, psiA=0.5, Sr=0.5)
        assert f'structure = "{st}"' in grd.structure_md.object
    d = grd.src_diag.data
    g = np.asarray(d["gamma"])
    m = g > 0.5
    num = 8 * g[m] ** 3 - 12 * g[m] ** 2 + 6 * g[m] - 1
    den = 11 * g[m] ** 3 - 19 * g[m] ** 2 + 11 * g[m] - 2
    np.testing.assert_allclose(np.asarray(d["psiA"])[m], num / den, rtol=1e-12)  # (6.26)


def test_graded_estimator_worked_example(grd):
    """§6.3: a normalised ratio of 1.86 gives γ = 0.46 (6.32)."""
    label = next(k for k in grd.presets if k.startswith("§6.3"))
    grd.apply_preset(label)
    assert grd._estimate == pytest.approx(0.46, abs=0.005)
    assert "0.462" in grd.estimate_md.object
    grd.controls.gamma = 0.1
    grd._apply_estimate()
    assert grd.controls.gamma == pytest.approx(0.46, abs=0.005)
    grd.ratio = 9.0
    assert "ratio must lie" in grd.estimate_md.object
    assert not grd.alert.visible  # an estimator error is not a solution error


def test_graded_bagnold_zA(grd):
    """Fig. 13 caption: ψ_A = 0.50 maps to z_A = 0.676 on the Bagnold profile (6.35)."""
    grd.apply_preset(next(k for k in grd.presets if k.startswith("Fig. 13c")))
    pts = grd.pts_xz.source.data
    i = list(pts["label"]).index("A")
    assert pts["y"][i] == pytest.approx(0.676, abs=5e-4)
    text = grd.downloads.objects[2].callback().getvalue()
    rows = {
        ln.split(",")[0]: ln.split(",") for ln in text.splitlines() if ln and not ln.startswith("#")
    }
    assert float(rows["A"][4]) == pytest.approx(0.676, abs=5e-4)


def test_graded_presets_apply(grd):
    for label in grd.presets:
        grd.apply_preset(label)
        assert not grd.alert.visible, label


def test_thinned_characteristics_are_nodes_of_the_exact_curves():
    """Drawn (ξ, ψ) characteristics keep ≤ CHAR_POINTS nodes, all exact nodes, ends kept."""
    from app.scenes.inflow_common import CHAR_POINTS, cached_characteristics, cached_xi_plot

    key = ("graded", 0.5, 0.5, "cubic", 0.9, None)
    full = [f for f in cached_characteristics(*key, 24) if f.xi.size]
    drawn = cached_xi_plot(*key, 24)["lines"]["characteristic"]
    assert len(drawn["xs"]) == len(full)
    assert max(f.xi.size for f in full) > CHAR_POINTS  # the thinning is exercised
    for f, x, y in zip(full, drawn["xs"], drawn["ys"], strict=True):
        x, y = np.asarray(x), np.asarray(y)
        assert x.size <= CHAR_POINTS
        assert (x[0], y[0], x[-1], y[-1]) == (f.xi[0], f.psi[0], f.xi[-1], f.psi[-1])
        # every drawn point is one of the curve's own nodes, in order
        idx = [
            int(np.flatnonzero((f.xi == a) & (f.psi == b))[0]) for a, b in zip(x, y, strict=True)
        ]
        assert idx == sorted(idx)


def test_joined_characteristics_split_back_to_the_drawn_lines(hom):
    """The characteristics travel as one NaN-separated line; lines_by_kind recovers each.

    The wire carries float32: every node is the float32 rounding of the drawn float64 node.
    """
    from app.scenes.inflow_common import cached_xi_plot

    hom.controls.param.update(gamma=0.9, phi0=0.5, Sr=0.5)
    d = hom.feat_xi.source.data
    assert list(d["kind"]).count("characteristic") == 1
    key = (*hom.key(), hom._xi_end)
    drawn = cached_xi_plot(*key, int(hom.n_characteristics))["lines"]["characteristic"]
    back = hom.feat_xi.lines_by_kind()["characteristic"]
    assert len(back["xs"]) == len(drawn["xs"]) > 5
    for a, b, c, e in zip(back["xs"], back["ys"], drawn["xs"], drawn["ys"], strict=True):
        np.testing.assert_array_equal(a, np.asarray(c, dtype=np.float32))
        np.testing.assert_array_equal(b, np.asarray(e, dtype=np.float32))


def test_thinned_features_are_nodes_of_the_exact_curves():
    """Drawn shocks/semi-shocks/fan edges keep ≤ FEATURE_POINTS exact nodes, ends kept."""
    from app.scenes.inflow_common import FEATURE_POINTS, cached_solution, cached_xi_plot

    key = ("graded", 0.5, 0.5, "cubic", 0.9, None)
    sol = cached_solution(*key)
    drawn = cached_xi_plot(*key, 24)["lines"]
    by_name = {f.name: f for f in sol.features}
    assert max(f.xi.size for f in sol.features) > FEATURE_POINTS  # the thinning is exercised
    n = 0
    for kind, d in drawn.items():
        if kind == "characteristic":
            continue
        for name, x, y in zip(d["name"], d["xs"], d["ys"], strict=True):
            f = by_name[name]
            x, y = np.asarray(x), np.asarray(y)
            assert x.size <= FEATURE_POINTS and f.kind == kind
            assert (x[0], y[0], x[-1], y[-1]) == (f.xi[0], f.psi[0], f.xi[-1], f.psi[-1])
            idx = [
                int(np.flatnonzero((f.xi == a) & (f.psi == b))[0])
                for a, b in zip(x, y, strict=True)
            ]
            assert idx == sorted(idx)
            n += 1
    assert n == len([f for f in sol.features if f.xi.size])


def test_joined_iso_lines_split_back_to_the_contours(hom):
    """The iso-lines travel as one NaN-separated row of the packed lines: contourpy's lines."""
    from app.plots import contour_lines, field_raster

    hom.controls.param.update(gamma=0.9, phi0=0.5, Sr=0.5)
    d = hom.feat_xz.source.data
    assert list(d["kind"]).count("iso-line") == 1 and d["kind"][0] == "iso-line"  # drawn first
    a, b = int(d["start"][0]), int(d["stop"][0])
    x = np.asarray(d["xs"][0])[a:b]
    pieces = np.split(x, np.flatnonzero(np.isnan(x)))
    pieces = [p[~np.isnan(p)] for p in pieces]
    assert [np.asarray(p) for p in hom.feat_xz.lines_by_kind()["iso-line"]["xs"]][0].size == (
        pieces[0].size
    )
    # independent: contour the same raster again
    from app.plots import simplify_lines
    from app.scenes.cache import cached_profile
    from app.scenes.inflow_common import LINE_TOLERANCE

    r = field_raster(hom.solution(), cached_profile("bagnold"), 400, 200)
    ref = contour_lines(r["xs"][::2], r["zs"][::2], r["image"][0][::2, ::2])
    tol = LINE_TOLERANCE
    drawn = simplify_lines({"iso": ref}, tol * hom._xi_end, tol)["iso"]  # nodes of contourpy's
    assert len(pieces) == len(drawn["xs"]) == len(ref["xs"]) > 3
    assert sum(p.size for p in pieces) < sum(np.size(c) for c in ref["xs"]) / 2
    for a, b in zip(pieces, drawn["xs"], strict=True):
        np.testing.assert_array_equal(a, np.asarray(b, dtype=np.float32))


@pytest.mark.parametrize(("cls", "name", "start"), [("hom", "phi0", 0.5), ("grd", "psiA", 0.5)])
def test_prefetch_serves_the_next_arrow_key_step_from_the_caches(cls, name, start, request):
    """After a one-slider step the neighbours are computed; the next step is all cache hits."""
    from panel.io.state import set_curdoc

    from app.scenes import inflow_common as ic

    scene = request.getfixturevalue(cls)
    scene.controls.param.update(gamma=0.9, Sr=0.5, **{name: start})
    doc = FakeServerDoc()
    with set_curdoc(doc):
        scene.controls.param.update(**{name: start + 0.005})  # a step to the right
        pre = [cb for cb in doc.timeouts if getattr(cb, "func", None) == scene._prefetch]
        assert len(pre) == 1  # the prefetch is scheduled, nothing computed yet
        doc.timeouts = pre
        while doc.timeouts:
            doc.timeouts.pop(0)()  # the event loop runs the prefetch (two neighbours)
    misses = (ic.cached_solution.cache_info().misses, ic.cached_xz_plot.cache_info().misses)
    plotted_before = np.array(scene.field_xz.values)
    scene.controls.param.update(**{name: start + 0.010})  # the next step: from the caches
    after = (ic.cached_solution.cache_info().misses, ic.cached_xz_plot.cache_info().misses)
    assert after == misses
    # and the prefetched drawing is the right one: it matches a fresh solve of that state
    plotted = np.array(scene.field_xz.values)
    assert np.abs(plotted - plotted_before).max() > 0.0
    from app.plots import field_raster
    from app.scenes.cache import cached_profile

    ref = field_raster(scene.solution(), cached_profile("bagnold"), 400, 200)
    np.testing.assert_array_equal(plotted, ref["image"][0])


@pytest.mark.parametrize("cls", ["hom", "grd"])
def test_prefetch_serves_the_next_characteristics_count_from_the_caches(cls, request):
    """A step of "characteristics drawn" prefetches the next count either way (the
    homogeneous slider steps by 4, the graded one by 1, as declared); the next step is all
    cache hits and draws the characteristics of the solution at that count."""
    from panel.io.state import set_curdoc

    from app.scenes import inflow_common as ic

    scene = request.getfixturevalue(cls)
    scene.controls.param.update(gamma=0.9, Sr=0.5)
    step = int(scene.param.n_characteristics.step)
    n0 = int(scene.n_characteristics)
    doc = FakeServerDoc()
    with set_curdoc(doc):
        scene.n_characteristics = n0 + step
        pre = [cb for cb in doc.timeouts if getattr(cb, "func", None) == scene._prefetch]
        assert len(pre) == 1
        doc.timeouts = pre
        while doc.timeouts:
            doc.timeouts.pop(0)()
    caches = (ic.cached_xi_plot, ic.cached_xz_plot, ic.cached_characteristics)
    misses = [c.cache_info().misses for c in caches]
    scene.n_characteristics = n0 + 2 * step  # the next step: from the caches
    assert [c.cache_info().misses for c in caches] == misses
    drawn = scene.feat_xi.lines_by_kind()["characteristic"]["xs"]
    want = scene.solution().characteristics(n0 + 2 * step)  # segcore, not the caches
    assert len(drawn) == len([f for f in want if f.xi.size > 1]) > 0


def test_prefetch_is_cancelled_by_a_newer_update(hom):
    from panel.io.state import set_curdoc

    from app.scenes import inflow_common as ic

    doc = FakeServerDoc()
    with set_curdoc(doc):
        hom.controls.param.update(phi0=0.3)
        (stale,) = [cb for cb in doc.timeouts if getattr(cb, "func", None) == hom._prefetch]
        hom.controls.param.update(phi0=0.6)  # a newer update before the prefetch ran
    misses = ic.cached_solution.cache_info().misses
    stale()  # the old prefetch does nothing
    assert ic.cached_solution.cache_info().misses == misses


def test_colour_codes_give_the_pixels_of_the_float_map():
    """uint8 codes through a [0, 256] map colour each pixel as φ through a [0, 1] map.

    The reference is BokehJS's LinearColorMapper rule, re-implemented here: the index is
    ⌊N (v − low)/(high − low)⌋ for low ≤ v < high and N − 1 at v = high.
    """
    from app.figures import PALETTE, colour_codes

    n = len(PALETTE)

    def bokeh_index(v, low, high):
        v = np.asarray(v, dtype=float)
        # the arithmetic of LinearColorMapper.value_to_index (BokehJS 3): norm_factor =
        # 1/(high − low), normed_interval = 1/n, index = ⌊(v − low)·norm_factor/interval⌋
        idx = np.floor((v - low) * (1.0 / (high - low)) / (1.0 / n)).astype(int)
        return np.where(v == high, n - 1, idx)

    rng = np.random.default_rng(7)
    phi = np.concatenate(
        [rng.random(20000), np.arange(257) / 256, [0.0, 1.0, 1 - 1e-16, 0.5 + 1e-16]]
    )
    phi = np.clip(phi, 0.0, 1.0).astype(np.float32)
    k = colour_codes(phi)
    assert k.dtype == np.uint8
    np.testing.assert_array_equal(bokeh_index(k, 0.0, 256.0), bokeh_index(phi, 0.0, 1.0))


@pytest.mark.parametrize("cls", [HomogeneousScene, GradedScene])
def test_every_step_of_the_characteristics_slider_draws_anew(cls):
    """One step of the "characteristics drawn" slider changes the characteristics drawn.

    segcore's homogeneous solution draws n // 4 lines per family of fig. 7, so its slider
    steps by 4; a step of 1 there would leave the picture (and the browser) unchanged.
    """
    scene = cls(Controls())
    scene.activate()
    step = int(scene.param.n_characteristics.step)
    widget = next(
        w for w in pn.Column(*scene.sidebar()).select(pn.widgets.IntSlider)
        if w.name == "characteristics drawn"
    )  # fmt: skip
    assert widget.step == step
    counts = []
    for n in range(12, 12 + 4 * step, step):
        scene.n_characteristics = n
        counts.append(len(scene.feat_xi.lines_by_kind()["characteristic"]["xs"]))
    assert all(np.diff(counts) > 0), counts
