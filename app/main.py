"""Entry point of the explorer: ``panel serve app`` (one :class:`Explorer` per session).

Gajjar & Gray (2014), J. Fluid Mech. 757 and Gajjar et al. (2016), J. Fluid Mech. 794,
made interactive.  Run from the project root::

    panel serve app --address 0.0.0.0 --port 5006 --liveness --allow-websocket-origin=HOST:5006

``app/`` has an ``__init__.py``, so the Bokeh server loads the directory as a package and
this script imports its siblings relatively (no ``sys.path`` edits); ``segcore`` is the
installed package.
"""

from __future__ import annotations

import panel as pn

from .shell import Explorer
from .tuning import install_paint_fix

pn.extension("katex", sizing_mode="stretch_width", notifications=False)
install_paint_fix(pn.state.curdoc)

Explorer().template().servable(title="segcore explorer")
