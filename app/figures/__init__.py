"""Bokeh building blocks shared by the explorer's scenes (Gajjar & Gray 2014, Gajjar *et al.* 2016).

Each block owns a few ``ColumnDataSource`` objects created once; ``update`` replaces their
``data`` in place, so figures are never re-created and the user's zoom survives slider moves.
The names are imported from here; they live in

- :mod:`app.figures.sync`: what a slider step sends and repaints (:func:`set_data`,
  :func:`live`, :class:`FittedRange`, :func:`axis_limits`);
- :mod:`app.figures.layers`: the live feature lines and φ fields, styled as in the papers
  (:class:`MergedFeatureLayer`, :class:`FieldLayer`);
- :mod:`app.figures.labels`: legends off the data, named points and pinned curves
  (:class:`PointLayer`, :class:`PinLayer`);
- :mod:`app.figures.build`: figure construction, projector styling, fitted texts and the
  Panel pieces around the figures (:func:`make_figure`, :func:`style_figures`,
  :func:`fit_text`, :func:`figure_grid`, :func:`csv_download`).
"""

from __future__ import annotations

from .build import (
    PROJECTOR_FONT_SCALE,
    PROJECTOR_HEIGHT_SCALE,
    TOOLS,
    button_style,
    caption,
    csv_download,
    figure_grid,
    fit_text,
    make_figure,
    style_figures,
)
from .labels import PinLayer, PointLayer, legend_above, legends_outside

# the per-line dash patterns, which app.scenes.breaking imports from here
from .layers import _DASH as _DASH
from .layers import (
    JOINED_KINDS,
    KIND_LABEL,
    KIND_STYLE,
    PALETTE,
    FieldLayer,
    MergedFeatureLayer,
    colour_codes,
)
from .sync import FittedRange, axis_limits, fit_extent, live, set_data

__all__ = [
    "PALETTE",
    "KIND_STYLE",
    "KIND_LABEL",
    "JOINED_KINDS",
    "TOOLS",
    "set_data",
    "make_figure",
    "live",
    "legend_above",
    "legends_outside",
    "FittedRange",
    "fit_extent",
    "axis_limits",
    "MergedFeatureLayer",
    "PointLayer",
    "PinLayer",
    "FieldLayer",
    "colour_codes",
    "PROJECTOR_FONT_SCALE",
    "PROJECTOR_HEIGHT_SCALE",
    "style_figures",
    "fit_text",
    "csv_download",
    "figure_grid",
    "caption",
    "button_style",
]
