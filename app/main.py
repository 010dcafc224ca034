"""Entry point of the explorer: ``panel serve app`` (one :class:`Explorer` per session).

Gajjar & Gray (2014), J. Fluid Mech. 757 and Gajjar et al. (2016), J. Fluid Mech. 794,
made interactive.  Run from the project root::

    panel serve app --address 0.0.0.0 --port 5006 --liveness --allow-websocket-origin=HOST:5006
"""

from __future__ import annotations

import sys
from pathlib import Path

# ``panel serve app`` runs this file as a script: make the project root importable so the
# package imports below work from any working directory (and inside the Docker image).
_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

import panel as pn  # noqa: E402

from app.figures import install_paint_fix  # noqa: E402
from app.shell import Explorer  # noqa: E402

# "mathjax": the figures' TeX labels (Bokeh math text) in every scene, also those built later
pn.extension("katex", "mathjax", sizing_mode="stretch_width", notifications=False)
install_paint_fix(pn.state.curdoc)

Explorer().template().servable(title="segcore explorer")
