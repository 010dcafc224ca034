"""Legends and labels of the explorer's figures: kept off the data, never overlapping.

Legends go above a figure's frame (:func:`legend_above`, :func:`legends_outside`; in
projector mode also those right of it), so they hide no curve of the solutions of Gajjar &
Gray (2014, *J. Fluid Mech.* 757) and Gajjar *et al.* (2016, *J. Fluid Mech.* 794).  Named
points (:class:`PointLayer`) and pinned curves (:class:`PinLayer`) carry text labels placed
by :func:`app.plots.place_labels` for the figure's axes.
"""

from __future__ import annotations

import weakref
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from bokeh.models import ColumnDataSource, LabelSet, Legend
from bokeh.plotting import figure

from ..plots import place_labels
from ..theme import MAX_PINS, PIN_STYLE, POINT
from .sync import axis_limits, live, set_data

__all__ = ["legend_above", "legends_outside", "PointLayer", "PinLayer"]


def legend_above(fig: figure, ncols: int | None = None) -> None:
    """Move the figure's legend above the frame, in place.

    There no live line passes under it, so it can stay on the primary canvas (painted once)
    and it hides no data.  ``ncols`` lays the entries out in that many columns (default: one
    entry per row).
    """
    leg = fig.legend[0]
    leg.orientation = "horizontal" if ncols else "vertical"
    if ncols:
        leg.ncols = int(ncols)
    leg.location = "top_left"
    leg.click_policy = "none"
    leg.label_text_font_size = "9.5pt"
    leg.spacing = 0
    leg.padding = 4
    fig.add_layout(leg, "above")


def legends_outside(figs: Iterable[figure]) -> None:
    """Move every legend still inside a frame above it, in place (legends never hide data).

    One entry gets one row; more entries are laid out in two columns.  A legend already
    beside the frame (:func:`legend_above`, a ``right`` legend) is left where it is.
    """
    for fig in figs:
        for leg in [r for r in fig.center if isinstance(r, Legend)]:
            n = len(leg.items)
            leg.orientation = "horizontal" if n > 1 else "vertical"
            if n > 1:
                leg.ncols = 2
            leg.location = "top_left"
            leg.background_fill_alpha = 1.0
            leg.label_text_font_size = "9.5pt"
            leg.spacing = 0
            leg.padding = 4
            fig.add_layout(leg, "above")


#: Legends that projector mode moved from the right of a figure to above its frame, with
#: their orientation and columns there.
_MOVED: weakref.WeakKeyDictionary[Any, list[tuple[Any, str, Any]]] = weakref.WeakKeyDictionary()


def _legends_above(fig: figure, projector: bool) -> None:
    """Projector mode: a legend right of the frame goes above it (and back), in place.

    In a half-width column with 1.45× text, a legend on the right would leave the frame
    (and the toolbar above it, whose tools then fold into an overflow menu) a third of
    the figure's width.
    """
    if projector and fig not in _MOVED:
        right = [r for r in fig.right if isinstance(r, Legend)]
        if not right:
            return
        _MOVED[fig] = [(leg, leg.orientation, leg.ncols) for leg in right]
        fig.right = [r for r in fig.right if not isinstance(r, Legend)]
        for leg in right:
            leg.orientation = "horizontal"
            leg.ncols = 2
        fig.above = [*fig.above, *right]
    elif not projector and fig in _MOVED:
        moved = _MOVED.pop(fig)
        legs = [leg for leg, _, _ in moved]
        fig.above = [a for a in fig.above if not any(a is leg for leg in legs)]
        for leg, orientation, ncols in moved:
            leg.orientation = orientation
            leg.ncols = ncols
        fig.right = [*fig.right, *legs]


#: The ``LabelSet`` properties of placed text labels and the source columns they read:
#: where (x, y), what (label), and the offsets (px) and alignment that
#: :func:`app.plots.place_labels` chooses.
_PLACED = {
    "x": "x",
    "y": "y",
    "text": "label",
    "x_offset": "dx",
    "y_offset": "dy",
    "text_align": "align",
}


def _label_source() -> ColumnDataSource:
    """An empty source of placed text labels (the columns of :data:`_PLACED`)."""
    return ColumnDataSource({col: [] for col in _PLACED.values()})


def _placed_labels(fig: figure, source: ColumnDataSource, **style: Any) -> LabelSet:
    """The text labels of ``source`` at their placed offsets, added to ``fig`` (in place)."""
    labels = LabelSet(source=source, text_baseline="bottom", **_PLACED, **style)
    fig.add_layout(labels)
    return labels


class PointLayer:
    """Named points (A, B, …) as markers with text labels that never overlap or clip.

    Each update places the labels (:func:`app.plots.place_labels`) for the figure's current
    axes: above right of the marker where that is free, else another side.
    """

    #: label font size (px; 12 pt)
    FONT_PX = 16.0

    def __init__(self, fig: figure, color: str = POINT, size: int = 9) -> None:
        self.fig = fig
        self.source = _label_source()
        self.renderer = fig.scatter(
            "x", "y", source=self.source, size=size, color=color, line_color="white"
        )
        self.labels = _placed_labels(
            fig,
            self.source,
            text_font_size=f"{self.FONT_PX * 0.75:g}pt",
            text_font_style="bold",
            text_color=color,
        )

    def make_live(self) -> None:
        """Draw markers and labels on the overlay level (see :func:`live`)."""
        live(self.renderer, self.labels)

    def limits(self, data: Mapping[str, Any]) -> tuple[tuple[float, float], tuple[float, float]]:
        """The axes the labels are placed for (:func:`axis_limits`)."""
        return axis_limits(self.fig, data)

    def update(self, data: Mapping[str, Any], xlim: Any = None, ylim: Any = None) -> None:
        """Show the points ``{x, y, label}``; labels placed for ``xlim``/``ylim`` (or the axes)."""
        cols = {k: data[k] for k in ("x", "y", "label")}
        fx, fy = self.limits(cols)
        cols.update(
            place_labels(
                cols["x"], cols["y"], cols["label"], xlim or fx, ylim or fy, font_px=self.FONT_PX
            )
        )
        set_data(self.source, cols)


class PinLayer:
    """Pinned curves of a figure: earlier states kept for comparison (thin, grey, dashed).

    :meth:`add` keeps a copy of some curves under a label naming their parameters; at most
    :data:`~app.theme.MAX_PINS` pins are kept (the oldest goes first), so what a session can
    pile up is bounded.  Each pin's label sits at the end of its longest curve.
    """

    def __init__(self, fig: figure, max_pins: int = MAX_PINS) -> None:
        self.fig = fig
        self.max_pins = int(max_pins)
        self.pins: list[dict[str, Any]] = []
        self.source = ColumnDataSource({"xs": [], "ys": [], "pin": [], "name": []})
        self.renderer = fig.multi_line("xs", "ys", source=self.source, **PIN_STYLE)
        self.label_source = _label_source()
        self.labels = _placed_labels(
            fig, self.label_source, text_font_size="9pt", text_color=PIN_STYLE["line_color"]
        )

    def add(
        self, label: str, xs: Sequence[Any], ys: Sequence[Any], names: Sequence[str] = ()
    ) -> None:
        """Pin the curves ``xs``/``ys`` (copied) under ``label``."""
        xs = [np.array(x, dtype=float) for x in xs]
        ys = [np.array(y, dtype=float) for y in ys]
        if not xs:
            return
        names = list(names) or [label] * len(xs)
        self.pins = [*self.pins, {"label": str(label), "xs": xs, "ys": ys, "names": names}]
        self.pins = self.pins[-self.max_pins :]
        self._push()

    def clear(self) -> None:
        """Remove every pin."""
        self.pins = []
        self._push()

    def _push(self) -> None:
        cols: dict[str, list[Any]] = {"xs": [], "ys": [], "pin": [], "name": []}
        at: dict[str, list[Any]] = {"x": [], "y": [], "label": []}
        for k, p in enumerate(self.pins):
            cols["xs"].extend(p["xs"])
            cols["ys"].extend(p["ys"])
            cols["pin"].extend([k] * len(p["xs"]))
            cols["name"].extend(f"{p['label']}: {n}" for n in p["names"])
            i = int(np.argmax([np.isfinite(x).sum() for x in p["xs"]]))
            ok = np.isfinite(p["xs"][i]) & np.isfinite(p["ys"][i])
            if ok.any():
                at["x"].append(float(p["xs"][i][ok][-1]))
                at["y"].append(float(p["ys"][i][ok][-1]))
                at["label"].append(p["label"])
        set_data(self.source, cols)
        lims = axis_limits(self.fig, at)
        at.update(place_labels(at["x"], at["y"], at["label"], *lims, font_px=12.0))
        set_data(self.label_source, at)
