"""Pure plotting data: ``segcore`` objects → column dictionaries for the explorer's figures.

Nothing here touches Panel or Bokeh models: every function maps a
:class:`~segcore.flux.Flux` or a :class:`~segcore.solution.Solution` (Gajjar & Gray 2014,
J. Fluid Mech. 757, part 2 of the reference) to plain dictionaries of numpy arrays/lists that
the scenes push into ``ColumnDataSource`` objects, that the tests assert on, and that the CSV
downloads serialise.  The same functions serve any ``Solution`` (inflow problems, breaking
waves, …), so new scenes reuse them.
"""

from __future__ import annotations

import io
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from segcore.flux import Flux
from segcore.solution import FEATURE_KINDS, Feature, Solution

__all__ = [
    "flux_curves",
    "flux_special_points",
    "flux_chords",
    "velocity_curves",
    "feature_lines",
    "characteristic_lines",
    "point_labels",
    "field_raster",
    "contour_lines",
    "join_lines",
    "columns_to_csv",
    "multiline_to_columns",
    "empty_lines",
    "densify",
    "simplify_mask",
    "simplify_lines",
    "lines_of",
    "raster_to_columns",
    "FRAME_PX",
    "label_box",
    "place_labels",
    "to_screen",
]

FloatArray = NDArray[np.float64]
ColumnData = dict[str, Any]


def empty_lines() -> ColumnData:
    """An empty multi-line column dictionary (``xs``, ``ys``, ``name``)."""
    return {"xs": [], "ys": [], "name": []}


# -------------------------------------------------------------------------------------
# flux scene (figs 3, 4 of part 2; fig. 7 of part 4)
# -------------------------------------------------------------------------------------


def flux_curves(flux: Flux, n: int = 401) -> ColumnData:
    """F(φ) and −F(φ) on ``n`` points (fig. 3, part 2)."""
    phi = np.linspace(0.0, 1.0, int(n))
    F = np.asarray(flux.F(phi), dtype=float)
    return {"phi": phi, "F": F, "negF": -F}


def velocity_curves(flux: Flux, Sr: float = 1.0, n: int = 401) -> ColumnData:
    """|w^l| and |w^s| of (3.1), part 2, against φ (fig. 4, part 2).

    w^l = S_r F/(1−φ) (upward, large) and w^s = −S_r F/φ (downward, small); the limits at
    φ → 1 and φ → 0 are the tangent slopes −F′(1) and F′(0).
    """
    phi = np.linspace(0.0, 1.0, int(n))
    wl = np.asarray(flux.w_large(phi, Sr), dtype=float)
    ws = np.asarray(flux.w_small(phi, Sr), dtype=float)
    return {"phi": phi, "one_minus_phi": 1.0 - phi, "wl": np.abs(wl), "ws": np.abs(ws)}


def flux_special_points(flux: Flux) -> ColumnData:
    """φ_max, φ_inf, φ_C = 1° and φ_D with their F values (part 2 §3, (3.5)–(3.9)).

    Points that do not exist for the flux (φ_inf, φ_C, φ_D of a convex F) are omitted.
    """
    names: list[str] = []
    phis: list[float] = []
    for name, value in (
        ("φ_max", flux.phi_max),
        ("φ_inf", flux.phi_inf),
        ("φ_C", flux.phi_crit),
        ("φ_D", flux.phi_D),
    ):
        if value is not None and 0.0 <= value <= 1.0:
            names.append(name)
            phis.append(float(value))
    phi = np.asarray(phis, dtype=float)
    F = np.asarray(flux.F(phi), dtype=float) if phi.size else np.zeros(0)
    return {"name": names, "phi": phi, "F": F, "negF": -F}


def flux_chords(flux: Flux, probe: float | None = None) -> ColumnData:
    """The chords of figs 3b (part 2) and 7b/d (part 4), drawn on −F.

    - ``1–φ_C``: tangent to F at φ_C (3.8) — the semi-shock chord;
    - ``φ_D–1``: tangent to F at φ = 1 (3.9);
    - for a probe concentration φ: the chords to (0, 0) and (1, 0), whose slopes are the
      small- and large-particle velocities (part 4 fig. 7b), and, for φ ≥ φ_inf of a
      non-convex flux, the semi-shock chord to its image point φ° (3.6).
    """
    out = empty_lines()

    def add(name: str, a: float, b: float) -> None:
        xs = np.array([a, b], dtype=float)
        out["xs"].append(xs)
        out["ys"].append(-np.asarray(flux.F(xs), dtype=float))
        out["name"].append(name)

    if not flux.convex and flux.phi_crit is not None and flux.phi_D is not None:
        add("1–φ_C (tangent at φ_C)", float(flux.phi_crit), 1.0)
        add("φ_D–1 (tangent at 1)", float(flux.phi_D), 1.0)
    if probe is not None and 0.0 <= probe <= 1.0:
        add("φ–(0,0): slope ∝ w^s", 0.0, probe)
        add("φ–(1,0): slope ∝ w^l", probe, 1.0)
        pinf = flux.phi_inf
        if not flux.convex and pinf is not None and probe >= pinf:
            img = float(flux.image(np.asarray(probe)))
            add("φ–φ° (semi-shock)", img, probe)
    return out


# -------------------------------------------------------------------------------------
# solutions in (ξ, ψ) and (x, z)
# -------------------------------------------------------------------------------------


def _map_psi(psi: FloatArray, profile: Any) -> FloatArray:
    return psi if profile is None else np.asarray(profile.z_of_psi(psi), dtype=float)


def densify(xi: FloatArray, psi: FloatArray, n: int = 48) -> tuple[FloatArray, FloatArray]:
    """Resample a polyline to at least ``n`` points (evenly in arc length along each piece).

    Straight (ξ, ψ) segments become curves in (x, z), so they need interior points before
    the map (4.2) is inverted.
    """
    if xi.size >= n or xi.size < 2:
        return xi, psi
    seg = np.hypot(np.diff(xi), np.diff(psi))
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0.0:
        return xi, psi
    t = np.linspace(0.0, s[-1], n)
    return np.interp(t, s, xi), np.interp(t, s, psi)


def thin(xi: FloatArray, psi: FloatArray, max_points: int) -> tuple[FloatArray, FloatArray]:
    """At most ``max_points`` of a polyline's own nodes, evenly spread by index, ends kept.

    The kept points are exact nodes of the curve (no interpolation), so a thinned line
    still lies on the solution; only the chords between them get longer.
    """
    if max_points < 2 or xi.size <= max_points:
        return xi, psi
    idx = np.unique(np.round(np.linspace(0.0, xi.size - 1, max_points)).astype(np.intp))
    return xi[idx], psi[idx]


def simplify_mask(
    xs: Sequence[FloatArray], ys: Sequence[FloatArray], tol_x: float, tol_y: float
) -> list[NDArray[np.bool_]]:
    """Nodes to keep so that each polyline stays within the tolerances of its own nodes.

    Ramer–Douglas–Peucker, vectorised over all polylines at once: every pass splits every
    open segment at its interior node farthest from the chord (distances in units of
    ``tol_x`` along x and ``tol_y`` along y), as long as that node is more than one unit
    away.  The kept nodes are a subset of the given nodes, in order, ends always kept, so
    a simplified curve still passes through exact points of the solution; every dropped
    node lies within the tolerance of the drawn chord.  A straight line keeps its two ends.
    """
    sizes = np.array([np.size(a) for a in xs], dtype=np.intp)
    if not sizes.size:
        return []
    X = np.concatenate([np.asarray(a, dtype=float) for a in xs]) / tol_x
    Y = np.concatenate([np.asarray(a, dtype=float) for a in ys]) / tol_y
    stops = np.cumsum(sizes)
    starts = stops - sizes
    keep = np.zeros(X.size, dtype=bool)
    has = sizes > 0
    keep[starts[has]] = True
    keep[stops[has] - 1] = True
    a, b = starts[sizes > 2], stops[sizes > 2] - 1
    while a.size:
        n = b - a - 1  # interior nodes of each open segment (all > 0)
        offs = np.cumsum(n) - n  # where each segment's interior nodes start in ``idx``
        seg = np.repeat(np.arange(a.size), n)
        idx = a[seg] + 1 + (np.arange(seg.size) - offs[seg])
        dx, dy = (X[b] - X[a])[seg], (Y[b] - Y[a])[seg]
        L = np.hypot(dx, dy)
        px, py = X[idx] - X[a][seg], Y[idx] - Y[a][seg]
        safe = np.where(L > 0.0, L, 1.0)
        d = np.where(L > 0.0, np.abs(px * dy - py * dx) / safe, np.hypot(px, py))
        d[~np.isfinite(d)] = np.inf  # a non-finite node (a break) is always kept
        # the farthest interior node of each segment (the first one on ties); the
        # interior nodes of a segment are contiguous, in order
        far = np.maximum.reduceat(d, offs)
        cand = np.flatnonzero(d == far[seg])
        first = cand[np.r_[0, np.flatnonzero(np.diff(seg[cand])) + 1]]
        split = d[first] > 1.0
        m = idx[first][split]
        keep[m] = True
        a2, b2 = a[split], b[split]
        a = np.concatenate([a2, m])
        b = np.concatenate([m, b2])
        inner = b - a > 1
        a, b = a[inner], b[inner]
    return np.split(keep, stops[:-1])


def simplify_lines(
    lines: Mapping[str, Mapping[str, Any]], tol_x: float, tol_y: float
) -> dict[str, ColumnData]:
    """Every polyline of ``{kind: {xs, ys, …}}`` reduced by :func:`simplify_mask`.

    One vectorised pass over all kinds together; the other columns are kept as they are.
    """
    kinds = [k for k, d in lines.items() if len(d.get("xs", []))]
    xs = [np.asarray(a, dtype=float) for k in kinds for a in lines[k]["xs"]]
    ys = [np.asarray(a, dtype=float) for k in kinds for a in lines[k]["ys"]]
    masks = iter(simplify_mask(xs, ys, tol_x, tol_y))
    pairs = iter(zip(xs, ys, strict=True))
    out: dict[str, ColumnData] = {}
    for kind, data in lines.items():
        d = dict(data)
        if kind in kinds:
            d["xs"], d["ys"] = [], []
            for _ in range(len(data["xs"])):
                (x, y), m = next(pairs), next(masks)
                d["xs"].append(x[m])
                d["ys"].append(y[m])
        out[kind] = d
    return out


def lines_of(
    features: Iterable[Feature], profile: Any, n_dense: int = 48, max_points: int = 0
) -> ColumnData:
    """Columns ``{xs, ys, name}`` of a multi-line glyph; ψ mapped to z when ``profile``.

    ``max_points > 0`` keeps at most that many nodes of each curve (:func:`thin`): the
    browser strokes and decodes fewer points per update.
    """
    feats = [f for f in features if f.xi.size]
    if not feats:
        return empty_lines()
    if max_points:
        thinned = [thin(f.xi, f.psi, max_points) for f in feats]
        feats = [Feature(f.name, f.kind, x, p) for f, (x, p) in zip(feats, thinned, strict=True)]
    if profile is not None:
        dense = [densify(f.xi, f.psi, n_dense) for f in feats]
        feats = [Feature(f.name, f.kind, x, p) for f, (x, p) in zip(feats, dense, strict=True)]
    # one inverse-map call for all curves together (vectorised over the concatenation)
    psi_all = np.concatenate([f.psi for f in feats])
    y_all = _map_psi(psi_all, profile)
    cuts = np.cumsum([f.psi.size for f in feats])[:-1]
    ys = np.split(y_all, cuts)
    return {"xs": [f.xi for f in feats], "ys": ys, "name": [f.name for f in feats]}


def feature_lines(
    solution: Solution,
    profile: Any = None,
    kinds: Sequence[str] = FEATURE_KINDS,
    max_points: int = 0,
) -> dict[str, ColumnData]:
    """Feature curves grouped by kind: ``{kind: {xs, ys, name}}``.

    With ``profile`` the ψ coordinate is mapped to z through the inverse of (4.2), part 2
    (the downstream coordinate is unchanged, x = ξ).  ``max_points > 0`` keeps at most that
    many exact nodes per curve (:func:`thin`).
    """
    return {
        k: lines_of((f for f in solution.features if f.kind == k), profile, max_points=max_points)
        for k in kinds
        if k != "characteristic"
    }


def characteristic_lines(solution: Solution, n: int = 24, profile: Any = None) -> ColumnData:
    """About ``n`` characteristics of the solution (thin lines of figs 7, 10, 13, part 2)."""
    return lines_of(solution.characteristics(n), profile)


def point_labels(solution: Solution, profile: Any = None) -> ColumnData:
    """The named points A, B, … as columns ``x``, ``y``, ``label``."""
    names = sorted(solution.points)
    if not names:
        return {"x": np.zeros(0), "y": np.zeros(0), "label": []}
    xi = np.array([solution.points[k][0] for k in names], dtype=float)
    psi = np.array([solution.points[k][1] for k in names], dtype=float)
    return {"x": xi, "y": _map_psi(psi, profile), "label": names}


def field_raster(
    solution: Solution,
    profile: Any = None,
    nx: int = 400,
    nz: int = 200,
    xlim: tuple[float, float] | None = None,
) -> ColumnData:
    """φ on a regular raster, as the columns of a Bokeh ``image`` glyph.

    Returns ``image`` (list holding one nz×nx float32 array), ``x``, ``y``, ``dw``, ``dh`` (lists of
    one float), and the axes ``xs`` and ``zs`` for the contour lines.  The raster is in
    (x, z) when ``profile`` is given and in (ξ, ψ) otherwise.
    """
    x, z, phi = solution.raster(nx, nz, profile, xlim=xlim)
    dx = (x[-1] - x[0]) / max(nx - 1, 1)
    dz = (z[-1] - z[0]) / max(nz - 1, 1)
    return {
        # float32 halves what travels to the browser; φ ∈ [0, 1] keeps ~1e-7 absolute accuracy
        "image": [np.ascontiguousarray(phi, dtype=np.float32)],
        "x": [float(x[0] - 0.5 * dx)],
        "y": [float(z[0] - 0.5 * dz)],
        "dw": [float(x[-1] - x[0] + dx)],
        "dh": [float(z[-1] - z[0] + dz)],
        "xs": x,
        "zs": z,
    }


def contour_lines(
    x: FloatArray,
    z: FloatArray,
    phi: FloatArray,
    levels: Sequence[float] = (0.1, 0.3, 0.5, 0.7, 0.9),
) -> ColumnData:
    """Iso-concentration lines of a raster (via contourpy): ``{xs, ys, name, level}``."""
    import contourpy

    gen = contourpy.contour_generator(x, z, phi, line_type=contourpy.LineType.Separate)
    out: ColumnData = {"xs": [], "ys": [], "name": [], "level": []}
    for lev in levels:
        for seg in gen.lines(float(lev)):
            out["xs"].append(seg[:, 0])
            out["ys"].append(seg[:, 1])
            out["name"].append(f"φ = {lev:g}")
            out["level"].append(float(lev))
    return out


def join_lines(data: Mapping[str, Any], name: str = "") -> ColumnData:
    """All polylines of ``{xs, ys, …}`` as ONE NaN-separated line (a break in the glyph).

    One float64 array per coordinate travels as one binary frame and is drawn as one path;
    used for lines that need no per-line hover name (the iso-concentration lines).
    """
    xs, ys = list(data.get("xs", [])), list(data.get("ys", []))
    if not xs:
        return {"xs": [], "ys": [], "name": [], "level": []}
    nan = np.array([np.nan])
    jx = np.concatenate([p for a in xs for p in (nan, np.asarray(a, dtype=float))][1:])
    jy = np.concatenate([p for a in ys for p in (nan, np.asarray(a, dtype=float))][1:])
    return {"xs": [jx], "ys": [jy], "name": [name], "level": [np.nan]}


# -------------------------------------------------------------------------------------
# CSV export
# -------------------------------------------------------------------------------------


def multiline_to_columns(data: Mapping[str, Any], group: str = "") -> dict[str, list[Any]]:
    """Flatten multi-line columns into long form: ``curve``, ``name``, ``x``, ``y``."""
    rows: dict[str, list[Any]] = {"group": [], "curve": [], "name": [], "x": [], "y": []}
    for i, (xs, ys) in enumerate(zip(data.get("xs", []), data.get("ys", []), strict=False)):
        xs = np.asarray(xs, dtype=float)
        ys = np.asarray(ys, dtype=float)
        name = data["name"][i] if "name" in data and i < len(data["name"]) else ""
        rows["group"].extend([group] * xs.size)
        rows["curve"].extend([i] * xs.size)
        rows["name"].extend([name] * xs.size)
        rows["x"].extend(xs.tolist())
        rows["y"].extend(ys.tolist())
    return rows


def columns_to_csv(columns: Mapping[str, Sequence[Any]], header: str = "") -> str:
    """Serialise equal-length columns as CSV text (``# header`` comment lines first)."""
    buf = io.StringIO()
    for line in header.splitlines():
        buf.write(f"# {line}\n")
    names = list(columns)
    buf.write(",".join(names) + "\n")
    cols = [
        list(np.asarray(columns[n]).tolist()) if not isinstance(columns[n], list) else columns[n]
        for n in names
    ]
    length = max((len(c) for c in cols), default=0)
    for i in range(length):
        cells = []
        for c in cols:
            v = c[i] if i < len(c) else ""
            if isinstance(v, float):
                cells.append(f"{v:.10g}")
            else:
                text = str(v)
                cells.append(f'"{text}"' if ("," in text or '"' in text) else text)
        buf.write(",".join(cells) + "\n")
    return buf.getvalue()


def raster_to_columns(
    data: Mapping[str, Any], xname: str = "x", zname: str = "z"
) -> dict[str, Any]:
    """A raster from :func:`field_raster` in long form: x, z, phi."""
    xs = np.asarray(data["xs"], dtype=float)
    zs = np.asarray(data["zs"], dtype=float)
    img = np.asarray(data["image"][0], dtype=float)
    X, Z = np.meshgrid(xs, zs)
    return {xname: X.ravel(), zname: Z.ravel(), "phi": img.ravel()}


# -------------------------------------------------------------------------------------
# point labels that neither overlap nor leave the frame
# -------------------------------------------------------------------------------------

#: The frame size (px) that labels are placed for: the narrowest figure of the explorer's
#: grid (a 440 px column less the axes; 340 px high less title, toolbar, axis and legend).
FRAME_PX = (360.0, 200.0)

#: Candidate label positions around a marker, in order of preference: the anchor offset
#: along x (px), where the text's box starts along y (``above``: 4 px over the marker,
#: ``below``: 4 px under it, ``mid``: centred on it), and the alignment at the anchor.
_CANDIDATES = (
    (6.0, "above", "left"),
    (-6.0, "above", "right"),
    (6.0, "below", "left"),
    (-6.0, "below", "right"),
    (9.0, "mid", "left"),
    (-9.0, "mid", "right"),
)


def _dy(where: str, font_px: float) -> float:
    """The ``y_offset`` (px, y up) of a bottom-baseline label ``where`` the marker."""
    h = 1.2 * font_px
    return {"above": 4.0, "below": -4.0 - h, "mid": -0.5 * h}[where]


def label_box(
    px: float, py: float, dx: float, dy: float, align: str, text: str, font_px: float
) -> tuple[float, float, float, float]:
    """Screen box (x0, x1, y0, y1; px, y up) of a label with offsets (dx, dy) at (px, py).

    As Bokeh draws a ``LabelSet`` with ``text_baseline="bottom"``: the anchor is the box's
    bottom left (``align="left"``) or bottom right (``"right"``) corner.  The text's width
    is estimated as 0.62 em per character (a bold sans-serif), its height as 1.2 em.
    """
    w, h = 0.62 * font_px * max(len(text), 1), 1.2 * font_px
    x0 = px + dx if align == "left" else px + dx - w
    return x0, x0 + w, py + dy, py + dy + h


def _overlap(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    dx = min(a[1], b[1]) - max(a[0], b[0])
    dy = min(a[3], b[3]) - max(a[2], b[2])
    return dx * dy if dx > 0 and dy > 0 else 0.0


def _outside(box: tuple[float, ...], frame: tuple[float, float]) -> float:
    """Area of ``box`` outside the frame [0, W] × [0, H]."""
    inside = _overlap(box, (0.0, frame[0], 0.0, frame[1]))
    return (box[1] - box[0]) * (box[3] - box[2]) - inside


def to_screen(
    x: Sequence[float],
    y: Sequence[float],
    xlim: tuple[float, float],
    ylim: tuple[float, float],
    frame: tuple[float, float] = FRAME_PX,
) -> list[tuple[float, float]]:
    """Data points as frame pixels (origin bottom left, y up) for the axes ``xlim``, ``ylim``."""
    (x0, x1), (y0, y1) = (float(v) for v in xlim), (float(v) for v in ylim)
    sx = frame[0] / (x1 - x0) if x1 > x0 else 0.0
    sy = frame[1] / (y1 - y0) if y1 > y0 else 0.0
    return [((float(a) - x0) * sx, (float(b) - y0) * sy) for a, b in zip(x, y, strict=True)]


def place_labels(
    x: Sequence[float],
    y: Sequence[float],
    labels: Sequence[str],
    xlim: tuple[float, float],
    ylim: tuple[float, float],
    *,
    font_px: float = 16.0,
    marker_px: float = 5.0,
    frame: tuple[float, float] = FRAME_PX,
) -> ColumnData:
    """Offsets of point labels so that no two overlap and none is clipped by the frame.

    Greedy, label by label (in the given order): the first of six positions around the
    marker (above right, above left, below right, below left, right, left) whose box
    (:func:`label_box`) stays inside the frame and clear of every label already placed and
    of every marker; if none is free, the one with the least overlap.  Returns the columns
    ``dx``, ``dy`` (px, y up) and ``align`` (``left``/``right``) for a ``LabelSet``.
    """
    pts = to_screen(x, y, xlim, ylim, frame)
    m = float(marker_px)
    markers = [(p - m, p + m, q - m, q + m) for p, q in pts]
    placed: list[tuple[float, ...]] = []
    out: ColumnData = {"dx": [], "dy": [], "align": []}
    for (p, q), text in zip(pts, labels, strict=True):
        best, best_cost = _CANDIDATES[0], np.inf
        for dx, where, align in _CANDIDATES:
            box = label_box(p, q, dx, _dy(where, font_px), align, str(text), font_px)
            cost = _outside(box, frame) * 4.0
            cost += sum(_overlap(box, b) for b in placed) * 2.0
            cost += sum(_overlap(box, b) for b in markers)
            if cost < best_cost:
                best, best_cost = (dx, where, align), cost
            if cost == 0.0:
                break
        dx, where, align = best
        dy = _dy(where, font_px)
        placed.append(label_box(p, q, dx, dy, align, str(text), font_px))
        out["dx"].append(dx)
        out["dy"].append(dy)
        out["align"].append(align)
    return out
