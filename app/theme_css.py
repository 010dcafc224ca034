"""Page CSS of the explorer: phone layout, projector mode, wrapping scene tabs.

The explorer shows the exact solutions of Gajjar & Gray (2014), *J. Fluid Mech.* 757 and
Gajjar *et al.* (2016), *J. Fluid Mech.* 794.  This module only holds static style sheets
(no visitor input ever reaches them):

- :data:`PAGE_CSS` goes into the document head.  Bokeh and Panel draw every component in
  its own shadow root, which a document style sheet cannot reach, but CSS custom properties
  and the root font size (``rem``) are inherited through shadow boundaries: projector mode
  scales the root font size, Bokeh's ``--bokeh-font-size`` (the base size of every widget),
  and sets ``--segcore-grid-min`` and ``--segcore-plot-order``, read by
  :func:`app.figures.figure_grid` (at most two plots per row, plots above the prose).
- :data:`SHADOW_CSS` goes into every component's shadow root (through the page's design,
  :class:`ExplorerDesign`): form controls (text boxes, selects) take the browser's fixed
  13.33 px instead of the page's size, so they scale with ``--segcore-text-scale``; a
  displayed equation (an inline block: MathJax's head style sheet does not reach into the
  shadow root) wider than a phone scrolls inside its own box.
- :data:`TABS_CSS` goes into the scene tabs' own shadow root: the tab headers wrap onto a
  second line instead of scrolling out of sight.
- :data:`PLOT_CSS` goes into every Bokeh pane: nothing of a figure reaches beyond its box
  sideways (titles and axis labels are shrunk to fit their canvas in the browser, see
  :func:`app.figures.fit_text`; this is the safety net while MathJax is still typesetting).

Projector mode is switched by the class :data:`PROJECTOR_CLASS` on ``<html>``
(see :class:`app.page.PageBridge`).
"""

from __future__ import annotations

import panel as pn
from panel.layout.base import ListPanel
from panel.theme.base import Inherit
from panel.viewable import Viewable

__all__ = [
    "PAGE_CSS",
    "SHADOW_CSS",
    "ROW_CSS",
    "LAYOUT_CSS",
    "TABS_CSS",
    "PLOT_CSS",
    "ExplorerDesign",
    "PROJECTOR_CLASS",
    "PROJECTOR_SCALE",
    "PHONE_MAX_PX",
]

#: Class on ``<html>`` while projector mode is on.
PROJECTOR_CLASS = "segcore-projector"

#: Scale of every text in projector mode (prose, equations, tables, sidebar, widgets).
PROJECTOR_SCALE = 1.45

#: Widest viewport (CSS px) laid out as a phone: sidebar above the plots, one plot per row.
PHONE_MAX_PX = 720

_BASE_PX = 16  # browsers' default root font size; Bootstrap's rem unit
_BOKEH_PX = 12  # BokehJS's default --bokeh-font-size

PAGE_CSS = f"""
/* -- phone: the sidebar stacks above the plots instead of squeezing them ------------- */
@media (max-width: {PHONE_MAX_PX}px) {{
  #content {{ flex-direction: column !important; flex-wrap: nowrap !important;
             overflow: auto !important; }}
  #content #sidebar {{ max-width: 100% !important; width: 100% !important; height: auto !important;
             border-right: none !important;
             border-bottom: 1px solid var(--bs-border-color); }}
  #main {{ width: 100% !important; max-width: 100% !important; padding-left: 0 !important;
          padding-right: 0 !important; }}
  /* a plot's title longer than the screen must not make the page scroll sideways */
  #main {{ overflow-x: clip !important; overflow-y: visible !important;
          max-height: none !important; }}
  #content {{ overflow-x: hidden !important; }}
  #header {{ flex-wrap: nowrap !important; padding-top: 4px; padding-bottom: 4px; }}
  #header .app-header {{ flex: 1 1 auto; min-width: 0; display: flex; align-items: center; }}
  #header a.title {{ font-size: 1rem !important; white-space: nowrap !important;
                    overflow: hidden; text-overflow: ellipsis; }}
  #header img.app-logo {{ height: 28px; }}
}}

/* -- projector: every text at least {PROJECTOR_SCALE}x, at most two plots per row ------ */
html.{PROJECTOR_CLASS} {{
  font-size: {_BASE_PX * PROJECTOR_SCALE:.1f}px;
  --bokeh-font-size: {_BOKEH_PX * PROJECTOR_SCALE:.1f}px;
  --segcore-text-scale: {PROJECTOR_SCALE};
  --segcore-grid-min: calc(50% - 4px);
  --segcore-plot-order: -1;
}}
html.{PROJECTOR_CLASS} body {{ font-size: 1rem; color: #000; }}
html.{PROJECTOR_CLASS} #header a.title {{ font-size: 1.6rem; }}
html.{PROJECTOR_CLASS} #sidebar {{
  --sidebar-width: 420px; max-width: 420px !important; width: 420px;
}}
"""

#: Style sheet of the scene tabs (inside their shadow root): headers wrap, none hides.
TABS_CSS = """
.bk-header { overflow: visible !important; }
.bk-headers-wrapper { flex-wrap: wrap !important; overflow: visible !important;
                      row-gap: 2px; }
.bk-tab { white-space: nowrap; }
"""

#: Inside every shadow root: form controls follow the text scale (browser default 13.33 px).
SHADOW_CSS = f"""
input, select, textarea, .bk-input {{
  font-size: calc(13.3333px * var(--segcore-text-scale, 1));
}}
.katex-display, mjx-container[display="true"] {{
  overflow-x: auto; overflow-y: hidden; max-width: 100%;
}}
/* MathJax's own style sheet (in the document head) does not reach into a shadow root,
   where a displayed equation stays an inline box, which cannot scroll: an inline block
   keeps its place in the sentence and a wide one (the two cases of xi_F) scrolls in it */
mjx-container[display="true"] {{ display: inline-block; vertical-align: middle; }}
@media (max-width: {PHONE_MAX_PX}px) {{
  :host {{ max-width: 100% !important; }}
  mjx-container:not([display="true"]) {{ display: inline-block; max-width: 100%;
    overflow-x: auto; overflow-y: hidden; vertical-align: middle; }}
}}
"""


#: Inside every layout (row, column, tabs): on a phone no layout is wider than the
#: screen, whatever minimum width its children add up to.
LAYOUT_CSS = f"""
@media (max-width: {PHONE_MAX_PX}px) {{
  :host {{ min-width: 0 !important; }}
}}
"""

#: Inside every row: on a phone, a row too wide for the screen (a few buttons) wraps.
ROW_CSS = f"""
@media (max-width: {PHONE_MAX_PX}px) {{
  :host {{ flex-wrap: wrap !important; }}
  .bk-panel-models-widgets-Button, .bk-panel-models-widgets-FileDownload {{ flex-shrink: 0; }}
  :host > .bk-panel-models-layout-Column, :host > .bk-panel-models-markup-HTML {{
    flex: 1 1 100% !important; }}
}}
"""


#: Inside every Bokeh pane: a figure's parts (a title's box wider than the figure, the
#: toolbar after it) never widen the page; vertically nothing is clipped (tooltips, menus).
PLOT_CSS = """
:host { overflow-x: clip !important; overflow-y: visible !important; }
"""


class ExplorerDesign(pn.theme.Bootstrap):
    """Panel's Bootstrap design plus :data:`SHADOW_CSS` in every component."""

    modifiers = {
        Viewable: {"stylesheets": [Inherit, SHADOW_CSS]},
        ListPanel: {"stylesheets": [Inherit, LAYOUT_CSS]},
        pn.Tabs: {"stylesheets": [Inherit, LAYOUT_CSS]},
        pn.Row: {"stylesheets": [Inherit, ROW_CSS]},
        pn.pane.Bokeh: {"stylesheets": [Inherit, PLOT_CSS]},
    }
