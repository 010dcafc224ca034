"""Bokeh building blocks shared by the explorer's scenes.

Each block owns a few ``ColumnDataSource`` objects created once; ``update`` replaces their
``data`` in place, so figures are never re-created and the user's zoom survives slider moves.

What a slider moves is drawn *live*: on Bokeh's ``overlay`` level (:func:`live`), over axes
that the server fits to the data (:class:`FittedRange`, a ``Range1d`` that changes only when
the data leave it or shrink well inside it, and never after the user has zoomed or panned).
BokehJS then repaints only a figure's overlay canvas on a slider step; the grid, axes, titles,
legends and static curves are painted once.  Line styles follow the papers (Gajjar & Gray 2014, part 2, figs 7, 10, 13):
shocks thick solid, semi-shocks thick dash-dot, fan edges thick dashed, characteristics thin.

Titles and axis labels (typeset by MathJax) are fitted to their figure in the browser
(:func:`fit_text`): in projector mode or a narrow column a long one is drawn smaller
rather than cut off at the canvas's edge.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Iterable, Mapping, Sequence
from io import StringIO
from typing import Any

import numpy as np
import panel as pn
from bokeh.models import (
    ColorBar,
    ColumnDataSource,
    CustomJS,
    CustomJSTransform,
    DataRange1d,
    HoverTool,
    LabelSet,
    LinearColorMapper,
    Range1d,
)
from bokeh.plotting import figure

from segcore.solution import FEATURE_KINDS

from .theme import MAX_PINS, PHI_PALETTE, PIN_STYLE, POINT
from .tuning import FIT_TEXT_JS, tuning_applies
from .tuning import UNPACK_JS as _UNPACK_JS
from .tuning import pack_lines as _pack

__all__ = [
    "PALETTE",
    "KIND_STYLE",
    "set_data",
    "make_figure",
    "live",
    "legend_above",
    "legends_outside",
    "FittedRange",
    "FeatureLayer",
    "MergedFeatureLayer",
    "PointLayer",
    "PinLayer",
    "FieldLayer",
    "colour_codes",
    "style_figures",
    "fit_text",
    "csv_download",
    "figure_grid",
    "caption",
    "button_style",
]


def _same(a: Any, b: Any) -> bool:
    """True if two column values are equal (arrays, lists of arrays, scalars).

    NaN equals NaN here: a curve with gaps (NaN where it is undefined, e.g. ξ_E of a flux
    without a point E) is the same curve when recomputed, and must not be re-sent, since
    re-sending it repaints what draws it, and a legend entry of it repaints the primary canvas.
    """
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        try:
            a, b = np.asarray(a), np.asarray(b)
        except ValueError:  # ragged lists of arrays
            return False
        if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
            return False
        return bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float) and a != a and b != b:
        return True  # both NaN
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


#: Columns that are lists of at most this many small arrays travel as JSON lists.
_MAX_LISTED = 20000


#: 1-D numeric arrays up to this size travel inside the JSON message, not as a frame
#: (a frame costs the browser about as much as encoding a few hundred floats as JSON).
_MAX_INLINE = 256
#: A list of arrays with at most this many points per array on average travels as JSON.
_MAX_AVERAGE = 200


def _wire(col: Any) -> Any:
    """A column in the cheapest form for the websocket.

    Bokeh sends every numpy array as its own binary websocket frame, each one a separate
    message event in the browser.  So a list of more than two small arrays (multi-line
    ``xs``/``ys``; a figure with 30 lines would cost 60 frames) and a short array (a few
    markers) become JSON lists; long arrays (e.g. NaN-joined lines,
    :func:`~app.plots.join_lines`) stay binary: one frame each, and no float-by-float JSON
    encoding on the server.
    """
    if isinstance(col, np.ndarray) and col.ndim == 1 and col.size <= _MAX_INLINE:
        if col.dtype.kind in "fiub":
            return col.tolist()
    if isinstance(col, (list, tuple)) and col and all(isinstance(a, np.ndarray) for a in col):
        if not all(a.ndim == 1 for a in col):
            return col
        total = sum(a.size for a in col)
        if len(col) > 2 and total <= _MAX_LISTED and total <= _MAX_AVERAGE * len(col):
            return [a.tolist() for a in col]  # many short lines: one JSON list
        # long lines stay binary (one frame each, no float-by-float encoding); short
        # ones travel inline
        return [a.tolist() if a.size <= _MAX_INLINE else a for a in col]
    return col


def _length(col: Any) -> int:
    return len(col) if hasattr(col, "__len__") else -1


def set_data(source: ColumnDataSource, data: Mapping[str, Any]) -> bool:
    """Replace the columns of ``source`` that changed; True if any did.

    A skipped assignment sends nothing to the browser, so a figure whose content did not
    move (a static curve, the characteristics when only the physical map changed) is not
    redrawn.  When only some columns changed and every length is kept (a curve on a fixed
    grid: the φ axis stays, F(φ) moves), only those columns are sent.  The comparison
    costs far less than serialising and re-rendering the columns.
    """
    new = {k: _wire(v) for k, v in data.items()}
    old = source.data
    if set(old) != set(new):
        source.data = new
        return True
    changed = [k for k in new if not _same(old[k], new[k])]
    if not changed:
        return False
    n = {_length(v) for v in new.values()} | {_length(v) for v in old.values()}
    if len(changed) < len(new) and len(n) == 1:
        source.data.update({k: new[k] for k in changed})  # one event naming those columns
    else:
        source.data = new
    return True


#: φ colour map of every concentration plot (one map for all scenes, :mod:`app.theme`).
PALETTE = PHI_PALETTE

#: Line style of each feature kind (as in the papers' figures).
KIND_STYLE: dict[str, dict[str, Any]] = {
    "shock": {"line_width": 3.2, "line_dash": "solid", "line_color": "#111111"},
    "semi-shock": {"line_width": 3.2, "line_dash": "dashdot", "line_color": "#111111"},
    "fan-edge": {"line_width": 3.0, "line_dash": "dashed", "line_color": "#111111"},
    "compression-edge": {"line_width": 2.6, "line_dash": "dotted", "line_color": "#111111"},
    "characteristic": {
        "line_width": 0.8,
        "line_dash": "solid",
        "line_color": "#333333",
        "line_alpha": 0.75,
    },
    "boundary": {"line_width": 1.2, "line_dash": "solid", "line_color": "#888888"},
    # drawing only (not a segcore feature kind): iso-concentration lines of a φ field
    "iso-line": {
        "line_width": 1.0,
        "line_dash": "solid",
        "line_color": "#5a2a05",
        "line_alpha": 0.7,
    },
}

KIND_LABEL = {
    "shock": "shock",
    "semi-shock": "semi-shock",
    "fan-edge": "fan edge",
    "compression-edge": "compression edge",
    "characteristic": "characteristics",
    "boundary": "boundary",
    "iso-line": "iso-concentration lines φ = 0.1, 0.3, 0.5, 0.7, 0.9",
}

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


def _range(spec: Any) -> Any:
    """``None`` → auto-ranging ``DataRange1d``; ``(lo, hi)`` → a fixed ``Range1d``."""
    if spec is None:
        return DataRange1d(range_padding=0.02, only_visible=True)
    if isinstance(spec, tuple):
        lo, hi = (float(v) for v in spec)
        return Range1d(lo, hi, reset_start=lo, reset_end=hi)
    return spec


def live(*items: Any) -> None:
    """Draw renderers or annotations on the ``overlay`` level, in place.

    A change to an overlay-level renderer makes BokehJS repaint only the figure's overlay
    canvas, not the grid, axes, title and legend of the primary canvas; the figure's ranges
    must then be fixed (``Range1d``), since a data range that follows the data repaints
    everything.  Items are drawn above the static content, in the order of the figure's
    renderers; a figure's legend should be live too if live curves can pass under it.
    """
    for item in items:
        item.level = "overlay"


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
    from bokeh.models import Legend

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


class FittedRange:
    """A fixed axis range that the server fits to the data, with hysteresis.

    The range changes only when the data leave it or fill less than ``shrink`` of it, so a
    slider step normally leaves the axes (and the primary canvas) untouched.  Once the user
    has panned or zoomed (the browser changed ``start``/``end``), the range is left alone
    until *reset* brings back the last fitted values.
    """

    def __init__(self, rng: Range1d, pad: float = 0.04, shrink: float = 0.55) -> None:
        self.range = rng
        self.pad = float(pad)
        self.shrink = float(shrink)
        self._set = (float(rng.start), float(rng.end))

    @property
    def zoomed(self) -> bool:
        """True if the user moved the range away from the last fitted values."""
        return (float(self.range.start), float(self.range.end)) != self._set

    def fit(self, lo: float, hi: float, force: bool = False) -> bool:
        """Make ``[lo, hi]`` visible (with padding); True if the range changed.

        ``force`` (a preset, a change of structure) frames ``[lo, hi]`` exactly, whatever
        the hysteresis or the user's zoom: the figure is then framed as in the paper.
        """
        lo, hi = float(lo), float(hi)
        if not (np.isfinite(lo) and np.isfinite(hi)) or (self.zoomed and not force):
            return False
        span = max(hi - lo, 1e-12)
        a, b = self._set
        if not force and a <= lo and hi <= b and span >= self.shrink * (b - a):
            return False
        a, b = lo - self.pad * span, hi + self.pad * span
        if (a, b) == self._set and not self.zoomed:
            return False
        self._set = (a, b)
        self.range.update(start=a, end=b, reset_start=a, reset_end=b)
        return True


class FeatureLayer:
    """One multi-line renderer per feature kind, styled as in the papers."""

    def __init__(
        self, fig: figure, kinds: Sequence[str] = FEATURE_KINDS, legend: bool = True
    ) -> None:
        self.sources: dict[str, ColumnDataSource] = {}
        self.renderers = {}
        for kind in kinds:
            src = ColumnDataSource({"xs": [], "ys": [], "name": []})
            kw: dict[str, Any] = dict(KIND_STYLE.get(kind, {}))
            if legend and kind != "boundary":
                kw["legend_label"] = KIND_LABEL.get(kind, kind)
            r = fig.multi_line("xs", "ys", source=src, **kw)
            self.sources[kind] = src
            self.renderers[kind] = r
        fig.add_tools(
            HoverTool(
                renderers=[r for k, r in self.renderers.items() if k != "characteristic"],
                tooltips=[("curve", "@name")],
                line_policy="nearest",
            )
        )
        if legend and fig.legend:
            fig.legend.location = "top_right"
            fig.legend.click_policy = "hide"
            fig.legend.background_fill_alpha = 0.7
            fig.legend.label_text_font_size = "9.5pt"
            fig.legend.spacing = 0
            fig.legend.padding = 4

    def update(self, lines: Mapping[str, Mapping[str, Any]]) -> None:
        """Replace the data of each kind present in ``lines`` (others are cleared)."""
        for kind, src in self.sources.items():
            data = lines.get(kind)
            set_data(src, data if data is not None else {"xs": [], "ys": [], "name": []})


#: Numeric dash patterns for per-line (vectorised) styles.
_DASH = {"solid": [], "dashed": [6, 4], "dotted": [2, 4], "dashdot": [6, 4, 2, 4]}


class MergedFeatureLayer:
    """All feature kinds of a figure in ONE multi-line source, styled per line.

    Same look as :class:`FeatureLayer` (styles of :data:`KIND_STYLE`), but an update is one
    source change instead of one per kind, which is what the browser pays for.  The legend
    uses static, empty proxy glyphs.  ``lines_by_kind()`` returns the per-kind columns.
    """

    def __init__(
        self, fig: figure, kinds: Sequence[str] = FEATURE_KINDS, legend: bool = True
    ) -> None:
        self.kinds = tuple(kinds)
        self.scale = 1.0
        self.source = ColumnDataSource(self._columns({}))
        # row 0 of ``xs`` holds every kind's line, x then y, packed; each row's [start, stop)
        # picks its own part in the browser (one binary frame for the whole figure)
        ux = CustomJSTransform(args={"src": self.source, "axis": 0}, v_func=_UNPACK_JS)
        uy = CustomJSTransform(args={"src": self.source, "axis": 1}, v_func=_UNPACK_JS)
        self.renderer = fig.multi_line(
            {"field": "xs", "transform": ux},
            {"field": "ys", "transform": uy},
            source=self.source,
            line_dash={"field": "line_dash"},
            line_width={"field": "line_width"},
            line_color={"field": "line_color"},
            line_alpha={"field": "line_alpha"},
        )
        self.renderer.tags = ["merged-features"]
        fig.add_tools(
            HoverTool(
                renderers=[self.renderer],
                tooltips=[("curve", "@name"), ("kind", "@kind")],
                line_policy="nearest",
            )
        )
        if legend:
            for kind in self.kinds:
                if kind == "boundary":
                    continue
                style = dict(KIND_STYLE.get(kind, {}))
                # one NaN point: nothing is drawn, but the legend shows the style
                fig.line([np.nan], [np.nan], legend_label=KIND_LABEL.get(kind, kind), **style)
            if fig.legend:
                fig.legend.location = "top_right"
                fig.legend.background_fill_alpha = 0.7
                fig.legend.label_text_font_size = "9.5pt"
                fig.legend.spacing = 0
                fig.legend.padding = 4
        self._lines: Mapping[str, Mapping[str, Any]] = {}

    def _columns(self, lines: Mapping[str, Mapping[str, Any]]) -> dict[str, list[Any]]:
        cols: dict[str, list[Any]] = {
            k: []
            for k in (
                "xs",
                "ys",
                "start",
                "stop",
                "name",
                "kind",
                "line_dash",
                "line_width",
                "line_color",
                "line_alpha",
            )
        }
        for kind in self.kinds:
            data = lines.get(kind)
            if not data:
                continue
            st = KIND_STYLE.get(kind, {})
            if not len(data.get("xs", [])):
                continue
            # one NaN-separated entry per kind: one binary array per column on the wire
            # instead of a JSON list of every point (Bokeh encodes lists item by item)
            cols["xs"].append(_join(data["xs"]))
            cols["ys"].append(_join(data["ys"]))
            names = [str(v) for v in data.get("name", [])]
            named = kind not in JOINED_KINDS and len(names) == len(data["xs"])
            cols["name"].append(", ".join(names) if named else KIND_LABEL.get(kind, kind))
            cols["kind"].append(kind)
            cols["line_dash"].append(_DASH.get(st.get("line_dash", "solid"), []))
            cols["line_width"].append(float(st.get("line_width", 1.0)) * self.scale)
            cols["line_color"].append(st.get("line_color", "#111111"))
            cols["line_alpha"].append(float(st.get("line_alpha", 1.0)))
        return _pack(cols)

    def make_live(self) -> None:
        """Draw the lines on the overlay level (see :func:`live`)."""
        live(self.renderer)

    def update(self, lines: Mapping[str, Mapping[str, Any]]) -> None:
        """Replace all lines (kinds missing from ``lines`` are cleared)."""
        self._lines = lines
        set_data(self.source, self._columns(lines))

    def set_scale(self, scale: float) -> None:
        """Scale the line widths (projector mode), in place."""
        if scale != self.scale:
            self.scale = float(scale)
            self.source.data = self._columns(self._lines)

    def lines_by_kind(self) -> dict[str, dict[str, list[Any]]]:
        """The plotted lines grouped by kind: ``{kind: {xs, ys, name}}``.

        Read back from the source, so the nodes are the float32 values the browser draws.
        """
        d = self.source.data
        out: dict[str, dict[str, list[Any]]] = {
            k: {"xs": [], "ys": [], "name": []} for k in self.kinds
        }
        packed = np.asarray(d["xs"][0], dtype=float) if len(d["xs"]) else np.zeros(0)
        n = int(d["stop"][-1]) if len(d["stop"]) else 0
        px, py = packed[:n], packed[n:]
        rows = zip(d["start"], d["stop"], d["name"], d["kind"], strict=True)
        for a, b, name, kind in rows:
            xs, ys = _split(px[int(a) : int(b)]), _split(py[int(a) : int(b)])
            names = str(name).split(", ")
            if kind in JOINED_KINDS or len(names) != len(xs):
                names = [f"{kind} {i + 1}" for i in range(len(xs))]
            out[kind]["xs"].extend(xs)
            out[kind]["ys"].extend(ys)
            out[kind]["name"].extend(names)
        return out


#: Kinds whose NaN-joined line is named after the kind (many thin lines, no per-line name);
#: the other kinds keep their curves' names ("AF, BF, FG") for the hover and the CSV.
JOINED_KINDS = frozenset({"characteristic", "iso-line"})


def _join(arrays: Sequence[Any]) -> np.ndarray:
    """Polylines as one array with a NaN between consecutive lines (a break in the glyph)."""
    parts: list[np.ndarray] = []
    for a in arrays:
        if parts:
            parts.append(np.array([np.nan]))
        parts.append(np.asarray(a, dtype=float))
    return np.concatenate(parts) if parts else np.zeros(0)


def _split(a: Any) -> list[np.ndarray]:
    """Inverse of :func:`_join`: the NaN-separated pieces of ``a``."""
    a = np.asarray(a, dtype=float)
    cuts = np.flatnonzero(np.isnan(a))
    pieces = (p[~np.isnan(p)] for p in np.split(a, cuts)) if a.size else ()
    return [p for p in pieces if p.size]


def axis_limits(
    fig: figure, data: Mapping[str, Any]
) -> tuple[tuple[float, float], tuple[float, float]]:
    """The figure's (x, y) axes; an auto range (unknown on the server) → the data's extent."""
    out = []
    for rng, col in ((fig.x_range, "x"), (fig.y_range, "y")):
        lo, hi = getattr(rng, "start", None), getattr(rng, "end", None)
        if lo is None or hi is None or not np.isfinite([lo, hi]).all() or hi <= lo:
            v = np.asarray(data.get(col, []), dtype=float)
            v = v[np.isfinite(v)]
            lo, hi = (float(v.min()), float(v.max())) if v.size else (0.0, 1.0)
            pad = 0.05 * (hi - lo) if hi > lo else 0.5
            lo, hi = lo - pad, hi + pad
        out.append((float(lo), float(hi)))
    return out[0], out[1]


class PointLayer:
    """Named points (A, B, …) as markers with text labels that never overlap or clip.

    Each update places the labels (:func:`app.plots.place_labels`) for the figure's current
    axes: above right of the marker where that is free, else another side.
    """

    #: label font size (px; 12 pt)
    FONT_PX = 16.0

    def __init__(self, fig: figure, color: str = POINT, size: int = 9) -> None:
        self.fig = fig
        self.source = ColumnDataSource(
            {"x": [], "y": [], "label": [], "dx": [], "dy": [], "align": []}
        )
        self.renderer = fig.scatter(
            "x", "y", source=self.source, size=size, color=color, line_color="white"
        )
        self.labels = LabelSet(
            x="x",
            y="y",
            text="label",
            source=self.source,
            x_offset="dx",
            y_offset="dy",
            text_align="align",
            text_baseline="bottom",
            text_font_size=f"{self.FONT_PX * 0.75:g}pt",
            text_font_style="bold",
            text_color=color,
        )
        fig.add_layout(self.labels)

    def make_live(self) -> None:
        """Draw markers and labels on the overlay level (see :func:`live`)."""
        live(self.renderer, self.labels)

    def limits(self, data: Mapping[str, Any]) -> tuple[tuple[float, float], tuple[float, float]]:
        """The axes the labels are placed for (:func:`axis_limits`)."""
        return axis_limits(self.fig, data)

    def update(self, data: Mapping[str, Any], xlim: Any = None, ylim: Any = None) -> None:
        """Show the points ``{x, y, label}``; labels placed for ``xlim``/``ylim`` (or the axes)."""
        from .plots import place_labels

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
        self.label_source = ColumnDataSource(
            {"x": [], "y": [], "label": [], "dx": [], "dy": [], "align": []}
        )
        self.labels = LabelSet(
            x="x",
            y="y",
            text="label",
            source=self.label_source,
            x_offset="dx",
            y_offset="dy",
            text_align="align",
            text_baseline="bottom",
            text_font_size="9pt",
            text_color=PIN_STYLE["line_color"],
        )
        fig.add_layout(self.labels)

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
        from .plots import place_labels

        lims = axis_limits(self.fig, at)
        at.update(place_labels(at["x"], at["y"], at["label"], *lims, font_px=12.0))
        set_data(self.label_source, at)


def colour_codes(phi: np.ndarray, n: int = len(PALETTE)) -> np.ndarray:
    """φ ∈ [0, 1] as the index of its colour in an ``n``-colour linear map (uint8).

    BokehJS's ``LinearColorMapper`` colours a value v in [low, high] with palette entry
    ⌊n (v − low)/(high − low)⌋, the top value taking the last entry.  With low = 0, high = 1
    that is min(⌊n φ⌋, n − 1); sending that integer k to a mapper with low = 0, high = n
    gives ⌊k⌋ = k: the same colour for every pixel, in a quarter of the bytes of float32.
    """
    if n > 256:
        raise ValueError(f"n must be at most 256 for uint8 codes, got {n}")
    k = np.floor(np.asarray(phi, dtype=np.float64) * n)
    return np.clip(np.nan_to_num(k, nan=0.0), 0, n - 1).astype(np.uint8)


class FieldLayer:
    """A φ heat map (image glyph) with iso-concentration lines and a colour bar."""

    def __init__(
        self, fig: figure, colorbar: bool = True, contours: bool = True, codes: bool = False
    ) -> None:
        # ``codes``: the browser receives the colour index of each pixel (uint8, a quarter of
        # float32) instead of φ; the same pixels (see :func:`colour_codes`)
        self.codes = bool(codes)
        self.values: np.ndarray | None = None  # the last φ raster, as computed
        n = len(PALETTE)
        self.mapper = LinearColorMapper(
            palette=PALETTE, low=0.0, high=float(n) if self.codes else 1.0
        )
        self.source = ColumnDataSource(
            {"image": [np.zeros((2, 2))], "x": [0.0], "y": [0.0], "dw": [1.0], "dh": [1.0]}
        )
        self.renderer = fig.image(
            image="image",
            x="x",
            y="y",
            dw="dw",
            dh="dh",
            source=self.source,
            color_mapper=self.mapper,
            level="image",
        )
        self.contour_source = ColumnDataSource({"xs": [], "ys": [], "name": [], "level": []})
        self.contour_renderer = fig.multi_line(
            "xs",
            "ys",
            source=self.contour_source,
            line_color="#5a2a05",
            line_width=1.0,
            line_alpha=0.7,
            visible=contours,
        )
        if colorbar:
            # its own mapper (same palette and limits): a colour bar sharing the image's
            # mapper re-lays out the whole figure whenever the image data change
            self.colorbar = ColorBar(
                color_mapper=LinearColorMapper(palette=PALETTE, low=0.0, high=1.0),
                title="φ",
                width=12,
                title_text_font_size="11pt",
                major_label_text_font_size="10pt",
            )
            fig.add_layout(self.colorbar, "right")

    def make_live(self) -> None:
        """Draw the heat map and iso-lines on the overlay level (see :func:`live`)."""
        live(self.renderer, self.contour_renderer)

    def update(self, raster: Mapping[str, Any], contours: Mapping[str, Any] | None = None) -> None:
        cols = {k: raster[k] for k in ("image", "x", "y", "dw", "dh")}
        self.values = np.asarray(raster["image"][0])
        if self.codes:
            cols["image"] = [colour_codes(self.values)]
        set_data(self.source, cols)
        if contours is not None:
            set_data(self.contour_source, contours)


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
#: Legends that projector mode moved from the right of a figure to above its frame, with
#: their orientation and columns there.
_MOVED: weakref.WeakKeyDictionary[Any, list[tuple[Any, str, Any]]] = weakref.WeakKeyDictionary()


def _legends_above(fig: figure, projector: bool) -> None:
    """Projector mode: a legend right of the frame goes above it (and back), in place.

    In a half-width column with 1.45× text, a legend on the right would leave the frame
    (and the toolbar above it, whose tools then fold into an overflow menu) a third of
    the figure's width.
    """
    from bokeh.models import Legend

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
    make_text: Callable[[], str], filename: str, label: str = "CSV", **kwargs: Any
) -> pn.widgets.FileDownload:
    """A download button whose CSV text is produced on click (never embedded up front)."""

    def _callback() -> StringIO:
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
