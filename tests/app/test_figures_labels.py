"""Legends and point labels never hide data (issue 10 C).

Checked on the plotted data: where each Legend sits in its figure, and the screen boxes of
the point labels, estimated here from the font size (0.62 em per bold character, 1.2 em
high) for the narrowest frame of the explorer's grid.  The points themselves come from
segcore's solutions (every named point must be labelled).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from bokeh.models import Legend

from app.controls import Controls
from app.plots import FRAME_PX
from app.scenes import SCENES
from app.scenes.breaking import BreakingScene
from app.scenes.graded import GradedScene
from app.scenes.homogeneous import HomogeneousScene


@pytest.mark.parametrize("spec", SCENES, ids=lambda s: s.slug)
def test_no_legend_inside_a_frame(spec):
    scene = spec.load()(Controls())
    n = 0
    for fig in scene.figures:
        assert not [r for r in fig.center if isinstance(r, Legend)], (spec.slug, fig.title.text)
        n += sum(isinstance(r, Legend) for r in (*fig.above, *fig.right, *fig.below, *fig.left))
    assert n >= 1 or spec.slug in ("solver-lab", "shearbox", "wave-formation")


def _boxes(layer):
    """Screen boxes of the labels of a PointLayer, from the source and the font size."""
    d = layer.source.data
    font = float(str(layer.labels.text_font_size).removesuffix("pt")) * 4.0 / 3.0
    (x0, x1), (y0, y1) = layer.limits(d)
    if layer is not None and hasattr(layer, "_test_lims"):
        (x0, x1), (y0, y1) = layer._test_lims
    W, H = FRAME_PX
    out = []
    for x, y, t, dx, dy, al in zip(
        d["x"], d["y"], d["label"], d["dx"], d["dy"], d["align"], strict=True
    ):
        px, py = (x - x0) / (x1 - x0) * W, (y - y0) / (y1 - y0) * H
        w, h = 0.62 * font * len(t), 1.2 * font
        left = px + dx if al == "left" else px + dx - w
        out.append((t, left, left + w, py + dy, py + dy + h))
    return out


def _check(layer, where):
    boxes = _boxes(layer)
    W, H = FRAME_PX
    for t, a, b, c, d in boxes:
        assert a >= -0.5 and b <= W + 0.5 and c >= -0.5 and d <= H + 0.5, (where, t, a, b, c, d)
    for (s, *p), (t, *q) in itertools.combinations(boxes, 2):
        ox = min(p[1], q[1]) - max(p[0], q[0])
        oy = min(p[3], q[3]) - max(p[2], q[2])
        assert not (ox > 0 and oy > 0), (where, s, t)


@pytest.mark.parametrize("scene_cls", [HomogeneousScene, GradedScene])
def test_inflow_point_labels_are_all_there_and_apart(scene_cls):
    s = scene_cls(Controls())
    s.activate()
    for label in s.presets:
        s.apply_preset(label)
        names = sorted(s._sol.points)
        assert sorted(s.pts_xi.source.data["label"]) == names
        assert sorted(s.pts_xz.source.data["label"]) == names
        _check(s.pts_xi, label)
        _check(s.pts_xz, label)


def test_the_corner_points_are_labelled_inside_the_frame():
    # B = (0, 1) of homogeneous inflow and C on ψ = 1 of graded inflow sat at the frame's edge
    s = HomogeneousScene(Controls(gamma=0.9, phi0=0.5, Sr=0.5, family="cubic"))
    s.activate()
    d = s.pts_xi.source.data
    i = list(d["label"]).index("B")
    assert (d["x"][i], d["y"][i]) == (0.0, 1.0)
    assert d["align"][i] == "left" and d["dy"][i] < 0  # below right of the top-left corner
    g = GradedScene(Controls(gamma=0.9, psiA=0.5, Sr=0.5, family="cubic"))
    g.activate()
    d = g.pts_xi.source.data
    i = list(d["label"]).index("C")
    assert np.isclose(d["y"][i], 1.0) and d["dy"][i] < 0


def test_breaking_wave_labels_apart():
    s = BreakingScene(Controls())
    s.activate()
    for label in s.presets:
        s.apply_preset(label)
        assert sorted(s.points.source.data["label"]) == sorted(
            k for k, v in s.sol.to_physical().points.items() if np.isfinite(v[0])
        )
        s.points._test_lims = (s._xlim(), (0.0, 1.0))
        _check(s.points, label)


def test_flux_scene_labels_apart_and_inside():
    from app.figures import axis_limits
    from app.scenes.flux import FluxScene

    s = FluxScene(Controls())
    s.activate()
    font = 11.0 * 4.0 / 3.0
    W, H = FRAME_PX
    for label in s.presets:
        s.apply_preset(label)
        groups = []
        d = s.src_pts.data
        for fig, ycol, key in ((s.fig_F, "F", "F"), (s.fig_negF, "negF", "nF")):
            groups.append((fig, d["phi"], d[ycol], d["name"], d[f"dx_{key}"], d[f"dy_{key}"],
                           d[f"al_{key}"]))  # fmt: skip
        w, p = s.src_wmax.data, s.pts_w.source.data
        groups.append((s.fig_w, [*p["x"], *w["phi"]], [*p["y"], *w["w"]],
                       [*p["label"], *w["label"]], [*p["dx"], *w["dx_w"]],
                       [*p["dy"], *w["dy_w"]], [*p["align"], *w["al_w"]]))  # fmt: skip
        for fig, xs, ys, texts, dxs, dys, als in groups:
            (x0, x1), (y0, y1) = axis_limits(fig, {"x": xs, "y": ys})
            boxes = []
            for x, y, t, dx, dy, al in zip(xs, ys, texts, dxs, dys, als, strict=True):
                px, py = (x - x0) / (x1 - x0) * W, (y - y0) / (y1 - y0) * H
                wd, ht = 0.62 * font * len(t), 1.2 * font
                left = px + dx if al == "left" else px + dx - wd
                boxes.append((t, left, left + wd, py + dy, py + dy + ht))
            for t, a, b, c, e in boxes:
                assert a >= -0.5 and b <= W + 0.5 and c >= -0.5 and e <= H + 0.5, (label, t)
            for (u, *q), (v, *r) in itertools.combinations(boxes, 2):
                ox = min(q[1], r[1]) - max(q[0], r[0])
                oy = min(q[3], r[3]) - max(q[2], r[2])
                assert not (ox > 0 and oy > 0), (label, u, v)


@pytest.mark.parametrize("gamma", [0.05, 0.35, 0.65, 0.9, 1.0])
def test_structure_strip_marks_and_names_the_current_gamma(gamma):
    s = BreakingScene(Controls(gamma=gamma))
    s.activate()
    d = s.strip_marker.data
    assert d["x"] == [gamma] and d["label"] == [f"current γ = {gamma:g}"]
    # the label stays inside the γ ∈ [0, 1] frame (10 pt bold text, 0.62 em per character)
    W = FRAME_PX[0]
    px = gamma * W
    w = 0.62 * 10.0 * 4.0 / 3.0 * len(d["label"][0])
    lo, hi = (
        (px + d["dx"][0], px + d["dx"][0] + w)
        if d["align"][0] == "left"
        else (px + d["dx"][0] - w, px + d["dx"][0])
    )
    assert lo >= 0.0 and hi <= W
    assert not [r for r in s.fig_strip.center if isinstance(r, Legend)]
