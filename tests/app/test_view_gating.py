"""Figures out of the browser's window are not redrawn, and are right once they come back.

The page reports the figures in view (``PageBridge``, ``{"in_view": [...]}``); a scene that
gates (``Scene.gates_view``) then pushes new data only into those.  The oracle is a second
explorer that draws every figure (no report, as outside a browser) at the same parameters:
each figure held back must keep its last picture while out of view, and hold exactly the
reference's data once it is in view again (or once an export or a CSV asks for it).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from bokeh.models import ColumnDataSource, GlyphRenderer

from app.page import MAX_WATCHED, PageBridge
from app.scenes import SCENES
from app.shell import Explorer

#: A live slider of each scene that gates, and two values of it (owner: controls or scene).
MOVES = {
    "homogeneous": ("controls", "gamma", 0.62, 0.63),
    "graded": ("controls", "psiA", 0.41, 0.43),
    "breaking": ("controls", "gamma", 0.62, 0.64),
    "cone": ("scene", "Q", 2.5, 3.1),
}


def _sources(fig: Any) -> list[ColumnDataSource]:
    return [r.data_source for r in fig.renderers if isinstance(r, GlyphRenderer)]


def _snapshot(fig: Any, skip: frozenset[str] = frozenset()) -> list[dict[str, Any]]:
    """The data of every source of ``fig`` (those whose id is in ``skip`` as ``None``)."""
    return [
        None if src.id in skip else {k: _plain(v) for k, v in src.data.items()}
        for src in _sources(fig)
    ]


def _plain(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.copy()
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple) and len(a) == len(b):
        if all(not isinstance(x, list | tuple | dict | np.ndarray) for x in (*a, *b)):
            try:
                return bool(np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True))
            except TypeError:
                return list(a) == list(b)
        return all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape:
            return False
        if a.dtype.kind in "fc" or b.dtype.kind in "fc":
            return bool(np.array_equal(a, b, equal_nan=True))
        return bool(np.array_equal(a, b))
    return bool(a == b) or (a != a and b != b)  # NaN == NaN


def _move(ex: Explorer, slug: str, value: float) -> None:
    owner, name, *_ = MOVES[slug]
    target = ex.controls if owner == "controls" else ex.scenes[slug]
    setattr(target, name, value)


def _explorer(slug: str) -> Explorer:
    ex = Explorer(query=f"scene={slug}")
    assert ex.scenes[slug].gates_view
    return ex


def test_every_scene_that_gates_is_covered() -> None:
    gating = {s.slug for s in SCENES if getattr(s.load(), "gates_view", False)}
    assert gating == set(MOVES)


@pytest.mark.parametrize("slug", sorted(MOVES))
def test_a_figure_out_of_view_keeps_its_picture_and_is_right_when_back(slug: str) -> None:
    ex, ref = _explorer(slug), _explorer(slug)
    sc = ex.scenes[slug]
    _, _, v1, v2 = MOVES[slug]
    _move(ex, slug, v1)
    _move(ref, slug, v1)
    moved_any = False
    for k, fig in enumerate(sc.figures):
        others = frozenset(f.id for f in sc.figures if f is not fig)
        sc.set_in_view(others)
        # a source the figure shares with one in view (the cone's h, ū, Fr) follows that one
        shared = frozenset(
            s.id for f in sc.figures if f is not fig for s in _sources(f)
        ) & frozenset(s.id for s in _sources(fig))
        before = _snapshot(fig, shared)
        _move(ex, slug, v2)
        _move(ref, slug, v2)
        assert not sc.alert.visible, sc.alert.object
        # out of view: not one column of the figure's own sources changed
        assert _same(_snapshot(fig, shared), before), (slug, k)
        # back in view: exactly what an explorer drawing every figure shows
        sc.set_in_view(frozenset(f.id for f in sc.figures))
        want = _snapshot(ref.scenes[slug].figures[k])
        assert _same(_snapshot(fig), want), (slug, k)
        moved_any |= not _same(want, before)
        v1, v2 = v2, v1
    assert moved_any  # the slider moves something the gating could have held back


@pytest.mark.parametrize("slug", sorted(MOVES))
def test_a_figure_in_view_is_always_up_to_date(slug: str) -> None:
    """Each figure alone in view follows every step at once (its sources may be shared
    with figures out of view)."""
    ex, ref = _explorer(slug), _explorer(slug)
    sc = ex.scenes[slug]
    _, _, v1, v2 = MOVES[slug]
    for k, fig in enumerate(sc.figures):
        sc.set_in_view(frozenset({fig.id}))
        for v in (v1, v2):
            _move(ex, slug, v)
            _move(ref, slug, v)
            assert not sc.alert.visible, sc.alert.object
            assert _same(_snapshot(fig), _snapshot(ref.scenes[slug].figures[k])), (slug, k, v)


@pytest.mark.parametrize("slug", sorted(MOVES))
def test_draw_all_brings_every_figure_up_to_date_and_keeps_the_view(slug: str) -> None:
    ex, ref = _explorer(slug), _explorer(slug)
    sc = ex.scenes[slug]
    sc.set_in_view(frozenset())  # nothing in view: nothing drawn
    _, _, v1, _ = MOVES[slug]
    _move(ex, slug, v1)
    _move(ref, slug, v1)
    sc.draw_all()
    assert sc.in_view == frozenset()
    for fig, want in zip(sc.figures, ref.scenes[slug].figures, strict=True):
        assert _same(_snapshot(fig), _snapshot(want))


def test_a_csv_download_draws_the_figures_out_of_view_first() -> None:
    ex, ref = _explorer("homogeneous"), _explorer("homogeneous")
    sc = ex.scenes["homogeneous"]
    sc.set_in_view(frozenset({sc.fig_phase.id}))  # the (x, z) field out of view
    ex.controls.phi0 = ref.controls.phi0 = 0.3
    button = sc.downloads.objects[1]  # "(x, z) field φ (CSV)"
    assert button.filename.endswith("_x_z_field.csv")
    assert button.callback().getvalue() == ref.scenes["homogeneous"]._csv_xz()


def test_the_export_bar_draws_the_figure_before_the_page_exports_it() -> None:
    ex, ref = _explorer("cone"), _explorer("cone")
    ex.template()
    sc = ex.scenes["cone"]
    sc.set_in_view(frozenset())
    sc.Q = ref.scenes["cone"].Q = 3.3
    png = ex.export_bar.rows_for("cone")[0].objects[1].objects[0]
    png.clicks += 1
    assert ex.bridge.export_request[:2] == [sc.figures[0].id, "png"]
    assert _same(_snapshot(sc.fig_h), _snapshot(ref.scenes["cone"].fig_h))


def test_the_shell_watches_the_figures_of_the_shown_scene_only_if_it_gates() -> None:
    ex = Explorer(query="scene=homogeneous")
    ex.template()
    sc = ex.scenes["homogeneous"]
    assert ex.bridge.figures == [f.id for f in sc.figures]
    ex.show("solver-lab")
    assert ex.bridge.figures == []
    ex.show("homogeneous")
    assert sc.in_view is None  # every figure drawn until the page reports again
    ex.bridge._handle_msg({"in_view": [sc.fig_phase.id]})
    assert sc.in_view == frozenset({sc.fig_phase.id})


def test_the_bridge_accepts_only_a_short_list_of_watched_ids() -> None:
    bridge = PageBridge(figures=["p1", "p2"])
    got: list[frozenset[str]] = []
    bridge.on_view(got.append)
    bridge._handle_msg({"in_view": ["p2", "p9"]})  # an unknown id is dropped
    assert got == [frozenset({"p2"})]
    for bad in (
        {"in_view": "p1"},
        {"in_view": [1, 2]},
        {"in_view": ["p1"] * (MAX_WATCHED + 1)},
        {"in_view": ["p" * 65]},
        {"in_view": None},
        ["in_view"],
    ):
        bridge._handle_msg(bad)
    assert got == [frozenset({"p2"})]


def test_a_figure_held_back_is_drawn_when_its_scene_is_shown_again() -> None:
    """Leave the scene with a figure out of view, come back: every figure is drawn (the
    page reports its view anew only after the scene is shown)."""
    ex, ref = _explorer("homogeneous"), _explorer("homogeneous")
    sc = ex.scenes["homogeneous"]
    sc.set_in_view(frozenset({sc.fig_phase.id}))
    ex.controls.phi0 = ref.controls.phi0 = 0.3
    held = _snapshot(sc.fig_xz)
    ex.show("flux")
    ex.show("homogeneous")
    want = _snapshot(ref.scenes["homogeneous"].fig_xz)
    assert not _same(held, want)
    assert _same(_snapshot(sc.fig_xz), want)


@pytest.mark.parametrize("slug", ["homogeneous", "graded", "breaking"])
def test_a_step_of_Dr_from_0_moves_no_figure_and_the_station_waits_for_its_view(slug: str) -> None:
    """D_r leaving 0 fills the station's figure, which stays laid out: no figure is shown or
    hidden, so the page's report of what is in view stays true.  With the station figure
    and the field under the contours out of view, the overlay is held back, and drawn once
    the station comes into view; back at 0 every figure is as in an explorer drawing every
    figure."""
    ex, ref = _explorer(slug), _explorer(slug)
    sc = ex.scenes[slug]
    station = sc.diffusion.figure
    field = sc.fig_field if slug == "breaking" else sc.fig_xz  # the contours are drawn on it
    others = frozenset(f.id for f in sc.figures if f is not station and f is not field)
    sc.set_in_view(others)
    shown = [f.visible for f in sc.figures]  # the breaking wave's fig. 16 inset is hidden
    assert station.visible
    for Dr in (0.002, 0.0):
        ex.controls.Dr = ref.controls.Dr = Dr
        assert not sc.alert.visible, sc.alert.object
        assert [f.visible for f in sc.figures] == shown and sc.in_view == others
        if Dr > 0:  # held back out of view, drawn once in view
            assert len(sc.diffusion.src_dr.data["phi"]) == 0
            sc.set_in_view(others | {station.id})
            assert len(sc.diffusion.src_dr.data["phi"]) > 0
            assert len(sc.diffusion.src_lines.data["xs"]) > 0
            sc.set_in_view(others)
        for fig, want in zip(sc.figures, ref.scenes[slug].figures, strict=True):
            assert _same(_snapshot(fig), _snapshot(want)), (slug, Dr)
