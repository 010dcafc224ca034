"""Projector styling of a figure (issue 10, D): taller figures, fitted texts, toolbar row."""

from __future__ import annotations

from app.figures import (
    PROJECTOR_FONT_SCALE,
    PROJECTOR_HEIGHT_SCALE,
    fit_text,
    make_figure,
    style_figures,
)


def _fit_callbacks(fig):
    return [
        cb
        for cbs in fig.js_property_callbacks.values()
        for cb in cbs
        if cb.tags == ["segcore-fit-text"]
    ]


def test_projector_scales_heights_and_records_the_sizes_to_fit():
    fig = make_figure(r"A long title $$\xi_F(\phi_0)$$", r"$$\phi_0$$", r"$$\xi_F$$", height=300)
    assert fig.toolbar_sticky is False  # the toolbar never shares the title's row
    assert fig.frame_align is False
    style_figures([fig], projector=True)
    assert fig.height == round(300 * PROJECTOR_HEIGHT_SCALE)
    assert fig.title.tags == [round(13 * PROJECTOR_FONT_SCALE, 1)]
    assert fig.title.text_font_size == f"{13 * PROJECTOR_FONT_SCALE:.1f}pt"
    assert all(ax.tags == [round(12 * PROJECTOR_FONT_SCALE, 1)] for ax in fig.axis)
    style_figures([fig], projector=False)
    assert fig.height == 300  # back to the height it was built with, not scaled twice
    assert fig.title.tags == [13.0] and fig.title.text_font_size == "13.0pt"
    assert all(ax.axis_label_text_font_size == "12.0pt" for ax in fig.axis)


def test_fit_callback_is_attached_once_and_listens_to_size_and_fonts():
    fig = make_figure("t", "x", "y")
    for _ in range(3):
        style_figures([fig], projector=True)
        fit_text(fig)
    cbs = _fit_callbacks(fig)
    assert len(cbs) == 2  # inner_width, inner_height: one callback object, two events
    assert len({id(cb) for cb in cbs}) == 1
    assert "change:text_font_size" in fig.title.js_property_callbacks
    assert all("change:axis_label_text_font_size" in ax.js_property_callbacks for ax in fig.axis)


def test_projector_moves_a_right_legend_above_the_frame_and_back():
    from bokeh.models import Legend

    fig = make_figure("t", "x", "y")
    fig.line([0, 1], [0, 1], legend_label="a")
    fig.line([0, 1], [1, 0], legend_label="b")
    leg = fig.legend[0]
    fig.add_layout(leg, "right")
    style_figures([fig], projector=True)
    assert not [r for r in fig.right if isinstance(r, Legend)]
    assert any(a is leg for a in fig.above) and leg.orientation == "horizontal"
    style_figures([fig], projector=True)  # twice: moved once
    assert sum(a is leg for a in fig.above) == 1
    style_figures([fig], projector=False)
    assert any(r is leg for r in fig.right) and not any(a is leg for a in fig.above)
    assert leg.orientation == "vertical"
