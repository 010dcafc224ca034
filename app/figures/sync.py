"""What a slider step costs the browser: changed columns only, repaints of overlays only.

The explorer redraws the exact solutions of Gajjar & Gray (2014, *J. Fluid Mech.* 757) and
Gajjar *et al.* (2016, *J. Fluid Mech.* 794) while a slider moves.  Each building block of
:mod:`app.figures` owns a few ``ColumnDataSource`` objects created once; :func:`set_data`
replaces their ``data`` in place, sending only the columns that changed, in the cheapest form
for the websocket, so figures are never re-created and the user's zoom survives slider moves.

What a slider moves is drawn *live*: on Bokeh's ``overlay`` level (:func:`live`), over axes
that the server fits to the data (:class:`FittedRange`, a ``Range1d`` that changes only when
the data leave it or shrink well inside it, and never after the user has zoomed or panned).
BokehJS then repaints only a figure's overlay canvas on a slider step; the grid, axes, titles,
legends and static curves are painted once.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from bokeh.models import ColumnDataSource, DataRange1d, Range1d
from bokeh.plotting import figure

__all__ = ["set_data", "live", "FittedRange", "fit_extent", "axis_limits"]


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
        if len(a) != len(b):
            return False
        try:  # the lists compared in C (a JSON column of floats: no NaN, the usual case)
            if a == b:
                return True
        except (TypeError, ValueError):  # arrays inside: compared one by one below
            pass
        return all(_same(x, y) for x, y in zip(a, b, strict=True))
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


class FittedRange:
    """A fixed axis range that the server fits to the data, with hysteresis.

    The range changes only when the data leave it or fill less than ``shrink`` of it, so a
    slider step normally leaves the axes (and the primary canvas) untouched.  Once the user
    has panned or zoomed (the browser changed ``start``/``end``), the range is left alone
    until *reset* brings back the last fitted values.

    On a refit that is not forced, room is left for data that keep growing with the slider
    (a lengthening wave): ``headroom`` (a fraction of the data's span) on each side (a pair:
    below and above), and on each side that moved outwards since the previous call,
    ``lookahead`` times that move (the data then stay inside for about ``lookahead`` more
    steps of the same size).  A forced fit with ``room`` leaves the same headroom.
    """

    def __init__(
        self,
        rng: Range1d,
        pad: float = 0.04,
        shrink: float = 0.55,
        headroom: float | tuple[float, float] = 0.0,
        lookahead: float = 0.0,
    ) -> None:
        self.range = rng
        self.pad = float(pad)
        self.shrink = float(shrink)
        low, high = headroom if isinstance(headroom, tuple) else (headroom, headroom)
        self.headroom = (float(low), float(high))
        self.lookahead = float(lookahead)
        self._set = (float(rng.start), float(rng.end))
        self._data: tuple[float, float] | None = None  # the data of the previous call

    @property
    def zoomed(self) -> bool:
        """True if the user moved the range away from the last fitted values."""
        return (float(self.range.start), float(self.range.end)) != self._set

    def fit(self, lo: float, hi: float, force: bool = False, room: bool = False) -> bool:
        """Make ``[lo, hi]`` visible (with padding); True if the range changed.

        ``force`` (a page load, a preset, a change of structure) frames ``[lo, hi]`` whatever
        the hysteresis or the user's zoom: exactly (the figure is then framed as in the
        paper), or, with ``room`` (a page load), with the headroom of a refit (the first
        slider steps then leave the axes where they are).
        """
        lo, hi = float(lo), float(hi)
        if not (np.isfinite(lo) and np.isfinite(hi)):
            return False
        prev, self._data = self._data, (lo, hi)
        if self.zoomed and not force:
            return False
        span = max(hi - lo, 1e-12)
        a, b = self._set
        if not force and a <= lo and hi <= b and span >= self.shrink * (b - a):
            return False
        a, b = lo - self.pad * span, hi + self.pad * span
        if not force or room:
            a -= self.headroom[0] * span
            b += self.headroom[1] * span
        if not force:
            a -= self.lookahead * max(prev[0] - lo if prev else 0.0, 0.0)
            b += self.lookahead * max(hi - prev[1] if prev else 0.0, 0.0)
        if (a, b) == self._set and not self.zoomed:
            return False
        self._set = (a, b)
        self.range.update(start=a, end=b, reset_start=a, reset_end=b)
        return True


def fit_extent(rng: FittedRange, parts: Sequence[Any], force: bool) -> bool:
    """Fit ``rng`` to the finite values of ``parts`` (arrays); True if the range changed.

    Nothing finite to fit: the range is left as it is.  A single value is framed ±0.5.
    """
    v = np.concatenate([np.ravel(np.asarray(p, dtype=float)) for p in parts] or [np.zeros(0)])
    v = v[np.isfinite(v)]
    if not v.size:
        return False
    lo, hi = float(v.min()), float(v.max())
    if hi - lo < 1e-12:
        lo, hi = lo - 0.5, hi + 0.5
    return rng.fit(lo, hi, force=force)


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
