"""A slider step repaints only the live (overlay) layer of each figure.

BokehJS repaints a figure's primary canvas (grid, axes, title, legend, static curves) when
a primary-level renderer or an axis range changes, and only the overlay canvas when only
overlay-level renderers changed.  These tests step each measured slider of the first three
scenes (and γ and S_r of the breaking wave; the cone's Q in ``test_cone_scene.py``) and check, on the plotted models, that (1) every
data source that changed feeds an overlay-level renderer, (2) no axis range moved, (3) no title changed, and (4)
the plotted data still follow the step (so nothing was simply frozen).  They also check :class:`FittedRange`'s rules.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from bokeh.models import ColumnDataSource, GlyphRenderer, LabelSet, Range1d

from app.controls import Controls
from app.figures import FittedRange
from app.scenes.breaking import BreakingScene
from app.scenes.flux import FluxScene
from app.scenes.graded import GradedScene
from app.scenes.homogeneous import HomogeneousScene


def _snapshot(figs: list[Any]) -> dict[int, dict[str, Any]]:
    """The column objects of every source of every figure (compared by identity)."""
    out: dict[int, dict[str, Any]] = {}
    for fig in figs:
        for m in fig.references():
            if isinstance(m, ColumnDataSource):
                out[id(m)] = dict(m.data)
    return out


def _moved(a: dict[str, Any], b: dict[str, Any]) -> bool:
    return set(a) != set(b) or any(a[k] is not b[k] for k in a)


def _levels(figs: list[Any]) -> dict[int, set[str]]:
    """Source id → levels of the renderers/annotations drawing it."""
    out: dict[int, set[str]] = {}
    for fig in figs:
        for m in fig.references():
            if isinstance(m, GlyphRenderer):
                out.setdefault(id(m.data_source), set()).add(m.level)
            elif isinstance(m, LabelSet) and m.source is not None:
                out.setdefault(id(m.source), set()).add(m.level)
    return out


def _titles(figs: list[Any]) -> list[str]:
    """The figures' titles: a new title text repaints the whole figure (a TeX title is
    typeset anew as well)."""
    return [f.title.text if f.title is not None else "" for f in figs]


def _ranges(figs: list[Any]) -> list[tuple[float, float]]:
    return [(f.x_range.start, f.x_range.end, f.y_range.start, f.y_range.end) for f in figs]


CASES = [
    (FluxScene, {"gamma": 0.9}, "gamma", 0.005),
    (FluxScene, {"gamma": 0.9, "Sr": 1.0}, "Sr", 0.005),  # fig. 4's velocities scale with S_r
    (HomogeneousScene, {"gamma": 0.9, "phi0": 0.5, "Sr": 0.5}, "Sr", 0.005),  # fig. 9's curves
    (HomogeneousScene, {"gamma": 0.65, "phi0": 0.5, "Sr": 0.5}, "gamma", 0.005),
    (GradedScene, {"gamma": 0.9, "psiA": 0.5, "Sr": 0.5}, "Sr", 0.005),
    (HomogeneousScene, {"gamma": 0.9, "phi0": 0.5, "Sr": 0.5}, "phi0", 0.005),
    (HomogeneousScene, {"gamma": 0.9, "phi0": 0.05, "Sr": 0.5}, "phi0", 0.005),
    (GradedScene, {"gamma": 0.9, "psiA": 0.5, "Sr": 0.5}, "psiA", 0.005),
    (GradedScene, {"gamma": 0.35, "psiA": 0.5, "Sr": 0.5}, "psiA", 0.005),
    (BreakingScene, {"gamma": 0.65, "alpha": 0.5, "Sr": 1.0, "profile": "linear"}, "gamma", 0.005),
    (BreakingScene, {"gamma": 0.35, "alpha": 0.5, "Sr": 1.0, "profile": "linear"}, "gamma", 0.005),
    (BreakingScene, {"gamma": 0.9, "Sr": 0.5}, "Sr", 0.005),
    (BreakingScene, {"gamma": 0.65, "Dr": 0.01}, "Dr", 0.0005),  # the D_r overlay
    # the velocity profile's parameter: the (x, z) figure only, its title unchanged
    (HomogeneousScene, {"gamma": 0.9, "profile": "linear", "alpha": 0.5}, "alpha", 0.005),
    (HomogeneousScene, {"gamma": 0.9, "profile": "exponential", "beta": 3.3}, "beta", 0.01),
    (GradedScene, {"gamma": 0.9, "profile": "linear", "alpha": 0.5}, "alpha", 0.005),
    (GradedScene, {"gamma": 0.9, "profile": "exponential", "beta": 3.3}, "beta", 0.01),
    (BreakingScene, {"gamma": 0.65, "profile": "linear", "alpha": 0.5}, "alpha", 0.005),
    (BreakingScene, {"gamma": 0.65, "profile": "exponential", "beta": 3.3}, "beta", 0.01),
]


@pytest.mark.parametrize(("cls", "start", "name", "step"), CASES)
def test_slider_step_changes_only_live_layers(cls, start, name, step):
    scene = cls(Controls())
    scene.activate()
    scene.controls.param.update(**start)
    figs = list(scene.figures)
    assert all(isinstance(f.x_range, Range1d) and isinstance(f.y_range, Range1d) for f in figs)
    levels = _levels(figs)
    for k in range(1, 4):  # a few steps of a drag
        before, ranges, titles = _snapshot(figs), _ranges(figs), _titles(figs)
        scene.controls.param.update(**{name: start[name] + k * step})
        after = _snapshot(figs)
        changed = [i for i in after if _moved(before[i], after[i])]
        assert changed, "the step must move something"
        for i in changed:
            assert levels.get(i, {"overlay"}) == {"overlay"}, (cls.__name__, name, levels.get(i))
        assert _ranges(figs) == ranges
        assert _titles(figs) == titles


def test_live_fields_follow_the_step():
    scene = HomogeneousScene(Controls())
    scene.activate()
    scene.controls.param.update(gamma=0.9, phi0=0.5, Sr=0.5)
    img0 = np.array(scene.field_xz.source.data["image"][0])
    scene.controls.phi0 = 0.505
    img1 = np.array(scene.field_xz.source.data["image"][0])
    assert img0.shape == img1.shape and np.abs(img1 - img0).max() > 0.01
    # the raster covers the steady ξ window, which contains the solution's own domain
    d = scene.field_xz.source.data
    W = scene._xi_end
    assert d["x"][0] + d["dw"][0] == pytest.approx(W, rel=0.02)
    sol = scene.solution()
    assert sol.domain[1] == pytest.approx(W, rel=1e-12)
    assert (scene.fig_xz.x_range.start, scene.fig_xz.x_range.end) == (0.0, W)


def test_window_is_refitted_when_the_domain_leaves_it():
    scene = HomogeneousScene(Controls())
    scene.activate()
    scene.controls.param.update(gamma=0.9, phi0=0.5, Sr=0.5)
    W0 = scene._xi_end
    scene.controls.Sr = 0.1  # ξ scales as 1/S_r: five times longer
    W1 = scene._xi_end
    natural = scene.solution().values["xi_F"]
    assert W1 > 4 * W0 and W1 >= 1.25 * natural
    assert scene.fig_xi.x_range.end == W1


def test_fitted_range_rules():
    r = Range1d(0.0, 1.0)
    f = FittedRange(r, pad=0.0, shrink=0.5)
    assert not f.fit(0.0, 0.8)  # inside and filling ≥ half: unchanged
    assert (r.start, r.end) == (0.0, 1.0)
    assert f.fit(0.0, 2.0) and (r.start, r.end) == (0.0, 2.0)  # data left the range
    assert (r.reset_start, r.reset_end) == (0.0, 2.0)  # reset brings back the fit
    assert f.fit(0.0, 0.5) and r.end == 0.5  # data shrank to a quarter
    r.update(start=0.1, end=0.3)  # the user zoomed (the browser changed the range)
    assert f.zoomed and not f.fit(0.0, 5.0) and (r.start, r.end) == (0.1, 0.3)
    r.update(start=0.0, end=0.5)  # reset
    assert not f.zoomed and f.fit(0.0, 5.0) and r.end == 5.0
    assert not f.fit(float("nan"), 1.0)


def test_set_data_sends_only_the_changed_columns():
    from bokeh.document import Document
    from bokeh.document.events import ColumnDataChangedEvent

    from app.figures import set_data

    phi = np.linspace(0.0, 1.0, 401)
    src = ColumnDataSource({"phi": phi, "F": phi * (1 - phi)})
    doc = Document()
    doc.add_root(src)
    seen: list[Any] = []
    doc.on_change(lambda e: seen.append(e))
    kept = src.data["phi"]
    assert set_data(src, {"phi": phi.copy(), "F": 0.5 * phi * (1 - phi)})
    assert src.data["phi"] is kept  # unchanged column not re-sent
    np.testing.assert_array_equal(src.data["F"], 0.5 * phi * (1 - phi))
    ev = [e for e in seen if isinstance(e, ColumnDataChangedEvent)]
    assert len(ev) == 1 and ev[0].cols == ["F"]
    assert not set_data(src, {"phi": phi, "F": 0.5 * phi * (1 - phi)})  # equal: nothing sent
    # a length change replaces everything (columns must stay equally long)
    assert set_data(src, {"phi": phi[:3], "F": phi[:3]})
    assert src.data["phi"] == phi[:3].tolist()  # short arrays travel inline as lists


@pytest.mark.parametrize(
    ("a", "b", "same"),
    [
        ([0.1, 0.2, 0.3], [0.1, 0.2, 0.3], True),
        ([0.1, 0.2, 0.3], [0.1, 0.2, 0.30000001], False),
        ([0.1, float("nan")], [0.1, float("nan")], True),  # NaN equals NaN (not in C)
        ([[0.0, 1.0], [2.0]], [[0.0, 1.0], [2.0]], True),  # a multi-line's JSON columns
        ([[0.0, 1.0], [2.0]], [[0.0, 1.0], [2.5]], False),
        ([np.arange(3.0), np.arange(2.0)], [np.arange(3.0), np.arange(2.0)], True),
        ([np.arange(3.0), np.arange(2.0)], [np.arange(3.0), np.arange(2.0) + 1], False),
        ([np.arange(3.0)], [np.arange(4.0)], False),
        ((1.0, 2.0), [1.0, 2.0], True),
        ([1.0, 2.0], [1.0], False),
    ],
)
def test_same_compares_column_values(a, b, same):
    """What :func:`set_data` takes for an unchanged column (and then does not send)."""
    from app.figures.sync import _same

    assert _same(a, b) is same
    assert _same(b, a) is same


def test_set_data_keeps_a_recomputed_curve_with_gaps():
    """NaN equals NaN: a recomputed curve with gaps (ξ_E where a flux has no point E) is the
    same curve, not re-sent (re-sending it repaints its figure, and its legend if any)."""
    from bokeh.document import Document
    from bokeh.document.events import ColumnDataChangedEvent, ColumnsPatchedEvent

    from app.figures import set_data

    x = np.linspace(0.0, 1.0, 201)  # short: travels inline as a JSON list
    z = np.linspace(0.0, 1.0, 1001)  # long: stays a binary array
    for t in (x, z):
        y = np.where(t < 0.3, np.nan, t**2)
        src = ColumnDataSource({"t": [], "y": []})
        doc = Document()
        doc.add_root(src)
        assert set_data(src, {"t": t, "y": y})
        seen: list[Any] = []
        doc.on_change(lambda e, seen=seen: seen.append(e))
        assert not set_data(src, {"t": t.copy(), "y": y.copy()})
        kinds = (ColumnDataChangedEvent, ColumnsPatchedEvent)
        assert not [e for e in seen if isinstance(e, kinds)]
        # a real change is still sent: a gap filled, a gap opened
        y2 = y.copy()
        y2[10] = 0.5  # t[10] < 0.3 was a gap
        assert set_data(src, {"t": t, "y": y2})
        y3 = y2.copy()  # (a long column is kept as given: not y2 itself)
        y3[-1] = np.nan
        assert set_data(src, {"t": t, "y": y3})
        assert not set_data(src, {"t": t, "y": y3.copy()})


def _primary_painters_of_live_data(fig: Any) -> list[str]:
    """Primary-level legends/colour bars that watch a live (overlay-level) renderer.

    BokehJS repaints a legend whenever a renderer of one of its entries changes (its data
    included), and a colour bar whenever its colour mapper does; on the primary level either
    repaints the whole figure on each slider step.
    """
    from bokeh.models import ColorBar, Legend

    live_mappers = {
        id(r.glyph.color_mapper)
        for r in fig.renderers
        if r.level == "overlay" and getattr(r.glyph, "color_mapper", None) is not None
    }
    bad = []
    for leg in fig.select(type=Legend):
        if leg.level == "overlay":
            continue  # repainted with the live content, on the overlay canvas
        for item in leg.items:
            live_ones = [r for r in item.renderers if r.level == "overlay"]
            if live_ones:
                bad.append(f"legend entry {item.label!r} of a live renderer")
    for bar in fig.select(type=ColorBar):
        if bar.level != "overlay" and id(bar.color_mapper) in live_mappers:
            bad.append(f"colour bar {bar.title!r} sharing a live image's mapper")
    return bad


def test_no_primary_legend_or_colour_bar_watches_live_data():
    """In every scene, what sits on a figure's primary canvas does not follow a live layer."""
    from app.scenes import SCENES

    n = 0
    for spec in SCENES:
        scene = spec.load()(Controls())
        for fig in scene.figures:
            assert not _primary_painters_of_live_data(fig), (spec.slug, fig.title.text)
            n += 1
    assert n >= 20


def test_the_rule_sees_a_live_legend_entry_and_a_shared_mapper():
    """The check of the rule above finds both faults, and accepts a live legend."""
    from bokeh.plotting import figure

    from app.figures import FieldLayer, live

    fig = figure()
    live(fig.line([0, 1], [0, 1], legend_label="current"))
    layer = FieldLayer(fig)  # the colour bar has a mapper of its own
    layer.make_live()
    bad = _primary_painters_of_live_data(fig)
    assert len(bad) == 1 and bad[0].startswith("legend entry")
    layer.colorbar.color_mapper = layer.mapper  # shared with the live image
    bad = _primary_painters_of_live_data(fig)
    assert len(bad) == 2 and bad[1].startswith("colour bar")
    live(*fig.legend)  # a legend on the overlay level is repainted with the live curves
    assert len(_primary_painters_of_live_data(fig)) == 1


def test_fitted_range_headroom_on_a_refit_only():
    r = Range1d(0.0, 1.0)
    f = FittedRange(r, pad=0.0, headroom=0.25)
    assert f.fit(0.0, 2.0) and (r.start, r.end) == (-0.5, 2.5)  # room for growing data
    assert not f.fit(0.0, 2.4)  # still inside: unchanged
    assert f.fit(0.0, 2.0, force=True) and (r.start, r.end) == (0.0, 2.0)  # framed tightly


def test_fitted_range_lookahead_leaves_room_for_steps_of_the_same_growth():
    r = Range1d(0.0, 1.0)
    f = FittedRange(r, pad=0.0, lookahead=4.0)
    assert not f.fit(0.0, 1.0)  # inside: the data are only recorded
    assert f.fit(-0.5, 1.0) and (r.start, r.end) == (-2.5, 1.0)  # grew left by 0.5: 4 × 0.5
    for lo in (-1.0, -1.5, -2.0, -2.5):  # four more steps of the same growth stay inside
        assert not f.fit(lo, 1.0)
    assert f.fit(-3.0, 1.0) and r.start == -5.0
    assert f.fit(-3.0, 1.0, force=True) and (r.start, r.end) == (-3.0, 1.0)  # framed tightly


def test_fit_extent_frames_the_finite_values_of_all_parts():
    from app.figures import fit_extent

    rng = FittedRange(Range1d(0.0, 1.0), pad=0.0)
    assert not fit_extent(rng, [], force=True)  # nothing to fit: left as it is
    assert not fit_extent(rng, [[np.nan, np.inf]], force=True)
    assert (rng.range.start, rng.range.end) == (0.0, 1.0)
    assert fit_extent(rng, [[2.0, 3.0], np.array([np.nan, 5.0])], force=True)
    assert (rng.range.start, rng.range.end) == (2.0, 5.0)  # NaN left out, parts joined
    assert fit_extent(rng, [[4.0]], force=True)
    assert (rng.range.start, rng.range.end) == (3.5, 4.5)  # a single value: ±0.5
