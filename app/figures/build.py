"""Construction and theming of the explorer's figures, and the Panel pieces around them.

One look for every figure of the solutions of Gajjar & Gray (2014, *J. Fluid Mech.* 757) and
Gajjar *et al.* (2016, *J. Fluid Mech.* 794): :func:`make_figure` builds a responsive figure;
:func:`style_figures` switches projector mode (large fonts, thick lines, taller figures) and
the SVG back end.  Titles and axis labels (typeset by MathJax) are fitted to their figure in
the browser (:func:`fit_text`): in projector mode or a narrow column a long one is drawn
smaller rather than cut off at the canvas's edge.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Iterable
from io import StringIO
from typing import Any

import panel as pn
from bokeh.models import CustomJS
from bokeh.plotting import figure

from ..tuning import FIT_TEXT_JS, tuning_applies
from .labels import _legends_above
from .sync import _range

__all__ = [
    "TOOLS",
    "make_figure",
    "PROJECTOR_FONT_SCALE",
    "PROJECTOR_HEIGHT_SCALE",
    "fit_text",
    "style_figures",
    "csv_download",
    "caption",
    "button_style",
    "figure_grid",
]


#: The toolbar of every figure (the tools of :func:`make_figure`).
TOOLS = "pan,wheel_zoom,box_zoom,reset,save"


def make_figure(
    title: str,
    x_label: str,
    y_label: str,
    *,
    height: int = 340,
    tools: str = TOOLS,
    **kwargs: Any,
) -> figure:
    """A responsive figure with auto-ranging axes that keep the user's zoom."""
    fig = figure(
        title=title,
        x_axis_label=x_label,
        y_axis_label=y_label,
        height=height,
        min_height=220,
        sizing_mode="stretch_width",
        tools=tools,
        toolbar_location="above",
        x_range=_range(kwargs.pop("x_range", None)),
        y_range=_range(kwargs.pop("y_range", None)),
        output_backend="canvas",
        **kwargs,
    )
    fig.toolbar.logo = None
    # the toolbar on a row of its own, not beside the title: a long title never pushes the
    # save and reset tools out of the figure
    fig.toolbar_sticky = False
    # each frame as wide as its own figure allows: Bokeh aligns the frames of the plots in
    # one layout by default, and one figure's legend on the right then narrows them all
    fig.frame_align = False
    fig.title.text_font_size = "13pt"
    fig.axis.axis_label_text_font_size = "12pt"
    fig.axis.major_label_text_font_size = "10.5pt"
    fig.axis.axis_label_text_font_style = "normal"
    fig.grid.grid_line_alpha = 0.35
    return fig


#: Scale of plot fonts in projector mode (as :data:`app.theme_css.PROJECTOR_SCALE`).
PROJECTOR_FONT_SCALE = 1.45
#: Scale of figure heights in projector mode: the larger title, legend and tick labels
#: take that much more of a figure's height, and the frame (the data) keeps its share.
PROJECTOR_HEIGHT_SCALE = 1.3


def fit_text(fig: figure) -> None:
    """Keep the title and axis labels of ``fig`` inside its canvas, in place (browser side).

    Each text is drawn at the size the server sets (recorded in its ``tags``) unless it
    would then be longer than the room it has (a title: from its start to the canvas's
    right edge; an axis label: centred on the frame, within the canvas), in which case
    the browser shrinks it to fit: long typeset titles and y labels in projector mode or
    in a narrow column are never cut.  Attached once per figure, on the Bokeh versions of
    :data:`app.tuning.TESTED` (:data:`app.tuning.FIT_TEXT_JS` reads BokehJS internals).
    """
    if any(getattr(cb, "tags", None) == ["segcore-fit-text"] for cb in _callbacks(fig)):
        return
    if not tuning_applies("bokeh"):  # BokehJS internals: the texts are then clipped, not fitted
        return
    cb = CustomJS(args={"fig": fig}, code=FIT_TEXT_JS)
    cb.tags = ["segcore-fit-text"]
    for prop in ("inner_width", "inner_height"):
        fig.js_on_change(prop, cb)
    fig.title.js_on_change("text_font_size", cb)
    for ax in fig.axis:
        ax.js_on_change("axis_label_text_font_size", cb)


def _callbacks(fig: figure) -> list[Any]:
    return [cb for cbs in fig.js_property_callbacks.values() for cb in cbs]


def _set_size(model: Any, prop: str, pt: float) -> None:
    """Set a font size (pt) and record it in ``tags`` as the size :func:`fit_text` aims at."""
    text = f"{pt:.1f}pt"
    if getattr(model, prop) != text:
        setattr(model, prop, text)
    if list(model.tags) != [round(pt, 1)]:
        model.tags = [round(pt, 1)]


#: Each figure's height as built (projector mode scales it).
_HEIGHTS: weakref.WeakKeyDictionary[Any, int] = weakref.WeakKeyDictionary()


def style_figures(figs: Iterable[figure], *, projector: bool = False, svg: bool = False) -> None:
    """Projector mode (large fonts, thick lines, taller figures, legends above the frames)
    and the SVG back end, in place.

    Titles and axis labels are fitted to their figure in the browser (:func:`fit_text`).
    """
    scale = PROJECTOR_FONT_SCALE if projector else 1.0
    for fig in figs:
        backend = "svg" if svg else "canvas"
        if fig.output_backend != backend:
            fig.output_backend = backend
        if fig.height is not None:
            base = _HEIGHTS.setdefault(fig, int(fig.height))
            height = round(base * (PROJECTOR_HEIGHT_SCALE if projector else 1.0))
            if fig.height != height:
                fig.height = height
        _set_size(fig.title, "text_font_size", 13 * scale)
        for ax in fig.axis:
            _set_size(ax, "axis_label_text_font_size", 12 * scale)
        fig.axis.major_label_text_font_size = f"{10.5 * scale:.1f}pt"
        _legends_above(fig, projector)
        fit_text(fig)
        for r in fig.renderers:
            glyph = getattr(r, "glyph", None)
            if glyph is None or not hasattr(glyph, "line_width"):
                continue
            if not isinstance(glyph.line_width, (int, float)):
                continue  # per-line widths (MergedFeatureLayer.set_scale handles those)
            base = r.tags[0] if r.tags else None
            if base is None:
                base = glyph.line_width if isinstance(glyph.line_width, (int, float)) else 1.0
                r.tags = [float(base)]
            glyph.line_width = float(base) * (1.35 if projector else 1.0)
        if fig.legend:
            for leg in fig.legend:
                leg.label_text_font_size = f"{9.5 * scale:.1f}pt"


def csv_download(
    make_text: Callable[[], str],
    filename: str,
    label: str = "CSV",
    *,
    before: Callable[[], None] | None = None,
    **kwargs: Any,
) -> pn.widgets.FileDownload:
    """A download button whose CSV text is produced on click (never embedded up front).

    ``before`` runs first (a scene's ``draw_all``: figures out of view are brought up to
    date, so the file holds what the parameters give, not a figure's last picture).
    """

    def _callback() -> StringIO:
        if before is not None:
            before()
        return StringIO(make_text())

    style = (
        {"color": "light"} if "color" in pn.widgets.FileDownload.param else {"button_type": "light"}
    )
    return pn.widgets.FileDownload(
        callback=_callback,
        filename=filename,
        label=label,
        embed=False,
        width=kwargs.pop("width", 170),
        **style,
        **kwargs,
    )


def caption(widget_cls: type, text: str) -> dict[str, str]:
    """The caption keyword of a widget: ``label`` on Panel ≥ 1.11, ``name`` on Panel 1.9."""
    return {"label": text} if "label" in widget_cls.param else {"name": text}


def button_style(widget_cls: type, style: str) -> dict[str, str]:
    """The colour keyword of a button: ``color`` on Panel ≥ 1.11, ``button_type`` before."""
    return {"color": style} if "color" in widget_cls.param else {"button_type": style}


def figure_grid(items: Iterable[Any], min_px: int = 440) -> pn.Column:
    """A responsive CSS grid: as many columns of ≥ ``min_px`` as fit (one on a phone).

    Projector mode (:mod:`app.theme_css`) sets ``--segcore-grid-min`` to half the width
    (at most two plots per row) and ``--segcore-plot-order`` to −1: a grid of figures is
    then drawn above the scene's prose.
    """
    items = list(items)
    has_plots = any(
        isinstance(o, pn.pane.Bokeh) or not isinstance(o, pn.viewable.Viewable) for o in items
    )
    order = "order: var(--segcore-plot-order, 0); " if has_plots else ""
    width = f"min(max({min_px}px, var(--segcore-grid-min, 0px)), 100%)"
    css = (
        ":host { display: grid !important; "
        f"grid-template-columns: repeat(auto-fit, minmax({width}, 1fr)) !important; "
        f"gap: 8px; align-items: start; {order}}}"
    )
    objs = [
        pn.pane.Bokeh(o, sizing_mode="stretch_width")
        if not isinstance(o, pn.viewable.Viewable)
        else o
        for o in items
    ]
    return pn.Column(*objs, sizing_mode="stretch_width", stylesheets=[css])
