"""Live layers of the explorer's figures: feature lines and φ fields, styled as in the papers.

Line styles follow Gajjar & Gray (2014, *J. Fluid Mech.* 757, part 2, figs 7, 10, 13): shocks
thick solid, semi-shocks thick dash-dot, fan edges thick dashed, characteristics thin.  A
:class:`MergedFeatureLayer` sends all lines of a figure as one float32 array
(:func:`app.tuning.pack_lines`, unpacked in the browser by :data:`app.tuning.UNPACK_JS`); a
:class:`FieldLayer` sends a φ raster, or its colour indices as uint8 (:func:`colour_codes`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from bokeh.models import ColorBar, ColumnDataSource, CustomJSTransform, HoverTool, LinearColorMapper
from bokeh.plotting import figure

from segcore.solution import FEATURE_KINDS

from ..theme import PHI_PALETTE
from ..tuning import UNPACK_JS as _UNPACK_JS
from ..tuning import pack_lines as _pack
from .sync import live, set_data

__all__ = [
    "PALETTE",
    "KIND_STYLE",
    "KIND_LABEL",
    "JOINED_KINDS",
    "MergedFeatureLayer",
    "FieldLayer",
    "colour_codes",
]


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


#: Numeric dash patterns for per-line (vectorised) styles.
_DASH = {"solid": [], "dashed": [6, 4], "dotted": [2, 4], "dashdot": [6, 4, 2, 4]}


class MergedFeatureLayer:
    """All feature kinds of a figure in ONE multi-line source, styled per line.

    Each kind is drawn in its style of :data:`KIND_STYLE` (or of ``styles``); an update is one
    source change whatever the number of kinds, which is what the browser pays for.  The
    legend uses static, empty proxy glyphs.  ``lines_by_kind()`` returns the per-kind columns.
    """

    def __init__(
        self,
        fig: figure,
        kinds: Sequence[str] = FEATURE_KINDS,
        legend: bool = True,
        styles: Mapping[str, Mapping[str, Any]] | None = None,
    ) -> None:
        self.kinds = tuple(kinds)
        #: line style of each kind: :data:`KIND_STYLE`, with ``styles`` replacing some kinds'
        self.styles = {**KIND_STYLE, **(styles or {})}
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
                style = dict(self.styles.get(kind, {}))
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
            st = self.styles.get(kind, {})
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
