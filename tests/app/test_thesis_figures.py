"""The multi-curve figures of the thesis, as drawn (issue 10 B).

Each figure must hold the curves its caption lists, in the caption's dash styles, with
values from outside the scene code: the cubic flux (3.4) of part 2 with a normalisation
A_γ found here by numerical maximisation, the quadratic (2.14), the closed forms (5.14) and
(3.9) of part 2, and segcore's exact solutions.
"""

from __future__ import annotations

import numpy as np
import pytest
from bokeh.models import GlyphRenderer, LinearAxis
from scipy import optimize

from app.controls import Controls
from app.scenes.flux import FluxScene
from app.scenes.homogeneous import HomogeneousScene

DASH = {"solid": [], "dashed": [6], "dashdot": [6, 4, 2, 4]}


def F_cubic(g: float, p):
    """(3.4) of part 2, normalised by a numerical maximum (max F = 1/4)."""
    res = optimize.minimize_scalar(
        lambda x: -x * (1 - x) * (1 - g * x),
        bounds=(0, 1),
        method="bounded",
        options={"xatol": 1e-12},
    )
    p = np.asarray(p, dtype=float)
    return 0.25 / (-res.fun) * p * (1 - p) * (1 - g * p)


def _style(r):
    g = r.glyph
    return (g.line_color, tuple(g.line_dash), g.line_width)


def _is_twin(r):
    """A legend's static twin of a live line: one NaN point, drawn in the line's style."""
    d = r.data_source.data
    y = np.asarray(d[r.glyph.y], dtype=float)
    return y.size == 1 and np.isnan(y).all()


def _lines(fig):
    """(legend label, dash pattern, x, y, colour) of every drawn line of ``fig``.

    A legend entry names either the line itself or its static twin (a live line's legend
    entry, :func:`app.figures.live`): the label then belongs to the live line drawn in the
    entry's style, as a reader of the figure matches them.
    """
    labels = {}
    for item in fig.legend[0].items:
        for r in item.renderers:
            labels[id(r)] = item.label["value"]
    lines = [
        r
        for r in fig.renderers
        if isinstance(r, GlyphRenderer) and type(r.glyph).__name__ == "Line"
    ]
    for twin in [r for r in lines if id(r) in labels and _is_twin(r)]:
        same = [r for r in lines if r.level == "overlay" and _style(r) == _style(twin)]
        assert len(same) == 1, (labels[id(twin)], len(same))  # one line per legend style
        labels.setdefault(id(same[0]), labels[id(twin)])
    out = []
    for r in lines:
        if _is_twin(r):
            continue
        d = r.data_source.data
        x = np.asarray(d[r.glyph.x], dtype=float)
        y = np.asarray(d[r.glyph.y], dtype=float)
        out.append((labels.get(id(r), ""), list(r.glyph.line_dash), x, y, r.glyph.line_color, r))
    return out


@pytest.fixture(scope="module")
def flux():
    s = FluxScene(Controls(gamma=0.5, Sr=1.0, family="cubic"))
    s.activate()
    return s


def test_fig3a_has_gamma_035_dashed_090_solid_and_the_quadratic(flux):
    lines = _lines(flux.fig_F)
    by = {lab: (dash, x, y, w) for lab, dash, x, y, w, _ in lines}
    dash, x, y, _ = by["γ = 0.35 (fig. 3a)"]
    assert dash == DASH["dashed"]
    np.testing.assert_allclose(y, F_cubic(0.35, x), atol=1e-9)
    dash, x, y, _ = by["γ = 0.90 (fig. 3a)"]
    assert dash == DASH["solid"]
    np.testing.assert_allclose(y, F_cubic(0.9, x), atol=1e-9)
    dash, x, y, _ = by["quadratic (2.14)"]
    np.testing.assert_allclose(y, x * (1 - x), atol=1e-12)
    # the inflexion of γ = 0.9 (grey circle): F″ = 0 at (1 + γ)/3γ, (3.5)
    r = next(it.renderers[0] for it in flux.fig_F.legend[0].items if it.label["value"] == "φ_inf")
    assert np.isclose(r.data_source.data["x"][0], (1 + 0.9) / (3 * 0.9))


def test_fig4_three_fluxes_upper_axis_and_points_abc(flux):
    lines = _lines(flux.fig_w)
    phi = np.linspace(0.0, 1.0, 401)
    inner = (phi > 1e-3) & (phi < 1 - 1e-3)
    for lab, dash, g in (
        ("quadratic", "solid", None),
        ("γ = 0.35", "dashed", 0.35),
        ("γ = 0.9", "dashdot", 0.9),
    ):
        mine = [ln for ln in lines if ln[0] == f"{lab} (fig. 4)"]
        assert len(mine) == 2  # large (grey) and small (black)
        F = phi * (1 - phi) if g is None else F_cubic(g, phi)
        for _, d, _x, y, colour, r in mine:
            assert d == DASH[dash]
            col = r.glyph.y
            ref = (
                F / (1 - np.where(inner, phi, 0.5))
                if col == "wl"
                else F / np.where(inner, phi, 0.5)
            )
            np.testing.assert_allclose(y[inner], ref[inner], rtol=1e-9)
            assert colour == ("#8a8a8a" if col == "wl" else "#111111")
    # the upper axis is 1 − φ, running the other way
    top = [a for a in flux.fig_w.above if isinstance(a, LinearAxis)]
    assert top and flux.fig_w.extra_x_ranges[top[0].x_range_name].start > 1.0
    # A: |w^s|(0) = F′(0); B: |w^l|(1) = −F′(1) (γ = 0.35); C: max |w^l| of γ = 0.9
    d = flux.pts_w.source.data
    pts = dict(zip(d["label"], zip(d["x"], d["y"], strict=True), strict=True))
    h = 1e-6
    assert np.isclose(pts["A"][1], F_cubic(0.35, h) / h, rtol=1e-4)
    assert np.isclose(pts["B"][1], F_cubic(0.35, 1 - h) / h, rtol=1e-4)
    res = optimize.minimize_scalar(
        lambda p: -F_cubic(0.9, p) / (1 - p),
        bounds=(0.01, 0.99),
        method="bounded",
        options={"xatol": 1e-10},
    )
    assert np.isclose(pts["C"][0], res.x, atol=1e-5) and np.isclose(pts["C"][1], -res.fun)
    # a group of large grains (C) rises faster than an isolated one, −F′(1) of γ = 0.9
    assert pts["C"][1] > 1.5 * F_cubic(0.9, 1 - h) / h


def test_the_paper_curves_toggle(flux):
    flux.paper = False
    assert not any(r.visible for r in flux.paper_renderers)
    flux.paper = True
    assert all(r.visible for r in flux.paper_renderers)


def test_fig9_curves_circles_and_the_xi_E_inset():
    s = HomogeneousScene(Controls())
    s.activate()
    s.apply_preset("Fig. 9: ξ_F(φ₀) curves, S_r = 0.5 (γ = 0.65)")
    Sr = 0.5
    lines = {ln[0]: ln for ln in _lines(s.fig_xiF)}
    for lab, dash, g in (
        ("γ = 0.35", "dashed", 0.35),
        ("γ = 0.65", "solid", 0.65),
        ("γ = 0.9", "dashdot", 0.9),
    ):
        _, d, x, y, _, _ = lines[lab]
        assert d == DASH[dash]
        pD = (1 - g) / g if g > 0.5 else 1.0
        ok = (x > 0.02) & (x < 0.98)
        # (5.14): ξ_F = φ₀(1−φ₀)/(S_r F(φ₀)) for φ₀ ≤ φ_D, φ₀/(−S_r F′(1)) above
        dF1 = (F_cubic(g, 1.0) - F_cubic(g, 1 - 1e-7)) / 1e-7
        ref = np.where(
            x <= pD, x * (1 - x) / (Sr * F_cubic(g, np.where(ok, x, 0.5))), x / (-Sr * dF1)
        )
        np.testing.assert_allclose(y[ok], ref[ok], rtol=1e-5)
    _, d, x, y, _, _ = lines["quadratic (γ = 0)"]
    ok = (x > 0.02) & (x < 0.98)
    np.testing.assert_allclose(y[ok], 1.0 / Sr, rtol=1e-9)  # φ₀(1−φ₀)/(S_r φ₀(1−φ₀))
    # black circles at φ₀ = φ_D of the two non-convex members
    c = s.src_ref_circles.data
    np.testing.assert_allclose(sorted(c["phi0"]), sorted([(1 - 0.65) / 0.65, (1 - 0.9) / 0.9]))
    # the inset holds ξ_E (5.8) of the same non-quadratic members, in the same styles
    inset = {ln[0]: ln for ln in _lines(s.fig_xiE)}
    for lab in ("γ = 0.35", "γ = 0.65", "γ = 0.9"):
        assert inset[lab][1] == lines[lab][1]
        xe = inset[lab][3]
        assert np.all(xe[np.isfinite(xe)] <= lines[lab][3][np.isfinite(xe)] + 1e-9)  # ξ_E ≤ ξ_F
    assert s.fig_xiE.y_range.end >= np.nanmax(inset["γ = 0.9"][3])
