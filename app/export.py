"""Export buttons of the explorer: PNG and SVG of every plot, and "copy link".

The plots are the exact solutions of Gajjar & Gray (2014), *J. Fluid Mech.* 757 and
Gajjar *et al.* (2016), *J. Fluid Mech.* 794.  Bokeh's save tool hides in a toolbar's
overflow menu; these are plain buttons.  A click first brings the scene's figures up to
date on the server (a figure scrolled out of view keeps its last picture until it comes
back: :meth:`app.scenes.base.Scene.draw_all`), then asks the page
(:class:`~app.page.PageBridge`, ``export_request``) to find the figure's ``PlotView`` and call
``PlotView.export("png" | "svg")`` (:data:`EXPORT_JS`: BokehJS paints the figure into a fresh
canvas or SVG context at the plot's size times ``devicePixelRatio``), then click a temporary
``<a download>`` link.  Nothing the visitor sent is rendered: the file names are fixed
slugs, the labels are the scenes' own static titles (escaped anyway).

"Copy link" writes ``window.location.href`` (which always holds the current parameters,
see :mod:`app.shell`) to the clipboard.

"CSV" (one per plot, made on click on the server) writes the data of every glyph of the
figure in long form, :func:`figure_csv`; the scenes' own CSV buttons, where they exist,
give the same data in the scene's own columns.
"""

from __future__ import annotations

import html
import re
from collections.abc import Mapping
from functools import partial
from typing import Any

import numpy as np
import panel as pn

from .controls import URL_PARAMETERS
from .figures import button_style, caption, csv_download
from .plots import columns_to_csv

__all__ = [
    "ExportBar",
    "EXPORT_JS",
    "COPY_LINK_JS",
    "export_buttons",
    "figure_csv",
    "figure_label",
    "slug",
]

#: At most this many CSV rows per plot (a bounded cost known before the click).
MAX_CSV_ROWS = 400_000

#: BokehJS: export the figure of model id ``id`` as ``kind`` ("png" | "svg") and download it
#: as ``name`` (run by the page bridge, :mod:`app.page`).
EXPORT_JS = """
const view = (window.Bokeh && Bokeh.index) ? Bokeh.index.find_one_by_id(id) : null;
if (view == null || view.export == null) { console.warn("segcore export: plot not on screen"); return; }
view.export(kind).to_blob().then((blob) => {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.style.display = "none";
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 10000);
});
"""

#: Copy the page address (with all parameters) to the clipboard; the label says it worked.
COPY_LINK_JS = """
const href = window.location.href;
const done = (ok) => {
  const label = cb_obj.label;
  cb_obj.label = ok ? "Link copied ✓" : "Copy failed: use the address bar";
  setTimeout(() => { cb_obj.label = label; }, 2000);
};
const fallback = () => {
  const t = document.createElement("textarea");
  t.value = href; t.setAttribute("readonly", ""); t.style.position = "fixed"; t.style.opacity = "0";
  document.body.appendChild(t); t.select();
  let ok = false; try { ok = document.execCommand("copy"); } catch (e) { ok = false; }
  t.remove(); done(ok);
};
if (navigator.clipboard && window.isSecureContext) {
  navigator.clipboard.writeText(href).then(() => done(true), fallback);
} else { fallback(); }
"""


def slug(text: str, limit: int = 40) -> str:
    """A file-name-safe ASCII slug of ``text`` (letters, digits, ``-``), at most ``limit``."""
    s = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
    return s[:limit].strip("-") or "plot"


def figure_label(fig: Any, index: int) -> str:
    """A short label for the ``index``-th figure of a scene (its title, shortened)."""
    title = getattr(getattr(fig, "title", None), "text", "") or ""
    title = " ".join(str(title).split())
    if len(title) > 42:
        title = title[:40].rstrip() + "…"
    return f"{index + 1}. {title}" if title else f"Plot {index + 1}"


def _unpacked(data: Mapping[str, Any]) -> dict[str, Any]:
    """Undo :func:`app.tuning.pack_lines` (all lines in row 0 of ``xs``), if it was applied."""
    if not {"start", "stop", "xs"} <= set(data) or not len(data["stop"]):
        return dict(data)
    packed = np.asarray(data["xs"][0], dtype=float)
    n = int(data["stop"][-1])
    out = dict(data)
    out["xs"] = [packed[int(a) : int(b)] for a, b in zip(data["start"], data["stop"], strict=True)]
    out["ys"] = [
        packed[n + int(a) : n + int(b)] for a, b in zip(data["start"], data["stop"], strict=True)
    ]
    del out["start"], out["stop"]
    return out


def _source_rows(data: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One row per point: list-of-array columns (lines, images) are spread out."""
    rows: list[dict[str, Any]] = []
    names = list(data)
    length = max((len(data[k]) for k in names if hasattr(data[k], "__len__")), default=0)
    for item in range(length):
        cells = {
            k: data[k][item] for k in names if hasattr(data[k], "__len__") and item < len(data[k])
        }
        arrays = {k: np.asarray(v) for k, v in cells.items() if np.ndim(v) >= 1}
        scalars = {k: v for k, v in cells.items() if k not in arrays}
        if not arrays:
            rows.append({"item": item, "point": 0, **scalars})
            continue
        size = max(a.size for a in arrays.values())
        flat = {k: a.ravel() for k, a in arrays.items()}
        for j in range(size):
            row = {"item": item, "point": j, **scalars}
            row.update({k: a[j] for k, a in flat.items() if j < a.size})
            rows.append(row)
            if len(rows) > MAX_CSV_ROWS:
                return rows
    return rows


def figure_csv(fig: Any, header: str = "") -> str:
    """The data of every glyph of ``fig`` as CSV: one row per point, in long form.

    Columns: ``layer`` (renderer number and glyph type), ``item`` (row of its data
    source), ``point`` (index along a line or, for an image, in row-major order), then the
    union of the data columns.  Packed multi-lines are unpacked first.  At most
    :data:`MAX_CSV_ROWS` rows; beyond that the file says it is cut.
    """
    rows: list[dict[str, Any]] = []
    cut = False
    for i, r in enumerate(getattr(fig, "renderers", [])):
        src = getattr(r, "data_source", None)
        data = getattr(src, "data", None)
        if not data:
            continue
        layer = f"{i + 1}:{type(getattr(r, 'glyph', r)).__name__}"
        for row in _source_rows(_unpacked(data)):
            rows.append({"layer": layer, **row})
        if len(rows) > MAX_CSV_ROWS:
            rows, cut = rows[:MAX_CSV_ROWS], True
            break
    names: dict[str, None] = {"layer": None, "item": None, "point": None}
    for row in rows:
        names.update(dict.fromkeys(row))
    cols = {k: [_cell(row.get(k, "")) for row in rows] for k in names}
    if cut:
        header += f"\ncut at {MAX_CSV_ROWS} rows"
    return columns_to_csv(cols, header=header.strip())


def _cell(v: Any) -> Any:
    """A CSV cell: numbers as numbers (NaN empty), anything else as text."""
    if isinstance(v, (np.floating, float)):
        return "" if not np.isfinite(v) else float(v)
    if isinstance(v, (np.integer, int)) and not isinstance(v, bool):
        return int(v)
    return "" if v is None else str(v)


def export_buttons(
    fig: Any, basename: str, on_export: Any
) -> tuple[pn.widgets.Button, pn.widgets.Button]:
    """The "PNG" and "SVG" buttons of one Bokeh figure (downloads ``basename.png|svg``).

    A click calls ``on_export(fig, kind, filename)`` on the server (:meth:`ExportBar.export`).
    """
    out = []
    for kind in ("png", "svg"):
        b = pn.widgets.Button(
            **caption(pn.widgets.Button, kind.upper()),
            width=58,
            margin=(2, 3),
            **button_style(pn.widgets.Button, "light"),
            css_classes=[f"segcore-export-{kind}"],
            description=f"Download this plot as {kind.upper()}",
        )
        b.on_click(lambda _e, kind=kind: on_export(fig, kind, f"{basename}.{kind}"))
        out.append(b)
    return out[0], out[1]


class ExportBar:
    """A sidebar card: PNG/SVG/CSV buttons for each plot of the visible scene, "copy link".

    The rows follow the visible scene (``explorer.scene``); a scene's buttons are built
    once and kept.  CSV buttons stay with each scene (next to its tables).
    """

    def __init__(self, explorer: Any) -> None:
        self.explorer = explorer
        self._requests = 0
        self.copy_link = pn.widgets.Button(
            **caption(pn.widgets.Button, "Copy link to this view"),
            sizing_mode="stretch_width",
            css_classes=["segcore-copy-link"],
            **button_style(pn.widgets.Button, "primary"),
        )
        self.copy_link.js_on_click(code=COPY_LINK_JS)
        self.rows = pn.Column(sizing_mode="stretch_width", margin=0)
        self._built: dict[str, list[Any]] = {}
        self.card = pn.Card(
            self.copy_link,
            self.rows,
            title="Export",
            collapsed=False,
            sizing_mode="stretch_width",
            css_classes=["segcore-export"],
        )
        explorer.param.watch(self._on_scene, "scene")
        self.refresh()

    def _on_scene(self, *_: Any) -> None:
        self.refresh()

    def rows_for(self, slug_: str) -> list[Any]:
        """The export rows of scene ``slug_`` (empty if it is not built)."""
        if slug_ in self._built:
            return self._built[slug_]
        scene = self.explorer.scenes.get(slug_)
        if scene is None:
            return []
        rows = []
        for i, fig in enumerate(getattr(scene, "figures", [])):
            label = figure_label(fig, i)
            base = f"segcore-{slug(slug_)}-{i + 1}"
            png, svg = export_buttons(fig, base, partial(self.export, scene))
            data = csv_download(
                lambda fig=fig, label=label: figure_csv(fig, self.header(slug_, scene, label)),
                f"{base}.csv",
                "CSV",
                before=getattr(scene, "draw_all", None),
                width=58,
                margin=(2, 3),
                css_classes=["segcore-export-csv"],
            )
            text = pn.pane.HTML(
                f"<span title='{html.escape(label)}'>{html.escape(label)}</span>",
                sizing_mode="stretch_width",
                margin=(2, 4, 0, 4),
                styles={"font-size": "0.85em", "overflow": "hidden", "white-space": "nowrap"},
            )
            buttons = pn.Row(png, svg, data, margin=0)
            rows.append(pn.Column(text, buttons, sizing_mode="stretch_width", margin=(0, 0, 4, 0)))
        self._built[slug_] = rows
        return rows

    def export(self, scene: Any, fig: Any, kind: str, name: str) -> None:
        """Bring ``scene``'s figures up to date, then have the page download ``fig``."""
        if hasattr(scene, "draw_all"):
            scene.draw_all()
        bridge = getattr(self.explorer, "bridge", None)
        if bridge is not None:
            self._requests += 1
            bridge.export_request = [fig.id, kind, name, str(self._requests)]

    def header(self, slug_: str, scene: Any, label: str) -> str:
        """The CSV header: scene, plot, and every parameter value it depends on."""
        values = {n: getattr(self.explorer.controls, n) for n in URL_PARAMETERS}
        values.update({n: getattr(scene, n) for n in getattr(scene, "url_parameters", ())})
        params = ", ".join(f"{k} = {v}" for k, v in values.items())
        return f"segcore explorer, scene {slug_}, plot {label}\n{params}"

    def refresh(self) -> None:
        """Show the rows of the visible scene."""
        rows = self.rows_for(self.explorer.scene)
        if not rows:
            rows = [pn.pane.Markdown("This scene has no plots to export.", margin=(4, 8))]
        self.rows.objects = rows
