"""Export buttons of the explorer: PNG and SVG of every plot, and "copy link".

The plots are the exact solutions of Gajjar & Gray (2014), *J. Fluid Mech.* 757 and
Gajjar *et al.* (2016), *J. Fluid Mech.* 794.  Bokeh's save tool hides in a toolbar's
overflow menu; these are plain buttons.  Each one runs in the browser only: it finds the
figure's ``PlotView`` and calls ``PlotView.export("png" | "svg")`` (BokehJS paints the
figure into a fresh canvas or SVG context at the plot's size times ``devicePixelRatio``),
then clicks a temporary ``<a download>`` link.  Nothing is computed on the server and
nothing the visitor sent is rendered: the file names are fixed slugs, the labels are the
scenes' own static titles (escaped anyway).

"Copy link" writes ``window.location.href`` (which always holds the current parameters,
see :mod:`app.shell`) to the clipboard.
"""

from __future__ import annotations

import html
import re
from typing import Any

import panel as pn

from .figures import button_style, caption

__all__ = ["ExportBar", "EXPORT_JS", "COPY_LINK_JS", "export_buttons", "figure_label", "slug"]

#: BokehJS: export ``fig`` as ``kind`` ("png" | "svg") and download it as ``name``.
EXPORT_JS = """
const find = (view) => {
  if (view == null) return null;
  if (view.model === fig) return view;
  for (const child of (view.children_views ? view.children_views() : [])) {
    const found = find(child);
    if (found != null) return found;
  }
  return null;
};
let view = null;
for (const root of Bokeh.index) { view = find(root); if (view != null) break; }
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


def export_buttons(fig: Any, basename: str) -> tuple[pn.widgets.Button, pn.widgets.Button]:
    """The "PNG" and "SVG" buttons of one Bokeh figure (downloads ``basename.png|svg``)."""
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
        b.js_on_click(args={"fig": fig, "kind": kind, "name": f"{basename}.{kind}"}, code=EXPORT_JS)
        out.append(b)
    return out[0], out[1]


class ExportBar:
    """A sidebar card: PNG/SVG buttons for each plot of the visible scene, "copy link".

    The rows follow the visible scene (``explorer.scene``); a scene's buttons are built
    once and kept.  CSV buttons stay with each scene (next to its tables).
    """

    def __init__(self, explorer: Any) -> None:
        self.explorer = explorer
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
            png, svg = export_buttons(fig, f"segcore-{slug(slug_)}-{i + 1}")
            text = pn.pane.HTML(
                f"<span title='{html.escape(label)}'>{html.escape(label)}</span>",
                sizing_mode="stretch_width",
                margin=(6, 4),
                styles={"font-size": "0.85em", "overflow": "hidden", "white-space": "nowrap"},
            )
            rows.append(pn.Row(text, png, svg, sizing_mode="stretch_width", margin=0))
        self._built[slug_] = rows
        return rows

    def refresh(self) -> None:
        """Show the rows of the visible scene."""
        rows = self.rows_for(self.explorer.scene)
        if not rows:
            rows = [pn.pane.Markdown("This scene has no plots to export.", margin=(4, 8))]
        self.rows.objects = rows
