"""The D_r > 0 station figure on a rendered page (homogeneous, graded, breaking).

The figure stays laid out whatever D_r: a step of D_r from 0 fills it and a step back
empties it, and neither changes the layout of the page.  Showing and hiding it made the
browser lay the whole page out anew on each such step (a 66 ms layout and repaint), and a
Bokeh pane whose ``visible`` changes on a rendered page once failed on the figure's
stylesheets ("internal error (TypeError): List parameter 'Bokeh.stylesheets' ...").  The
page is rendered here as the server renders it (``Template.server_doc``), and every change
the steps send is recorded.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import pytest
from bokeh.document import Document
from bokeh.document.events import ModelChangedEvent
from bokeh.models import LayoutDOM
from panel.io.state import set_curdoc

from app.shell import Explorer

_REQUEST = SimpleNamespace(arguments={}, headers={}, cookies={})


class _RenderedDoc(Document):
    """A served document (its session has an empty request); release redraws are dropped."""

    @property
    def session_context(self) -> Any:
        return SimpleNamespace(request=_REQUEST, id="test-session")

    def add_timeout_callback(self, cb: Any, ms: int) -> None:
        return None


#: Properties of a layout model whose change lays the page out anew.
LAYOUT = {"visible", "children", "width", "height", "sizing_mode", "min_width", "min_height"}


@pytest.mark.parametrize("scene", ["homogeneous", "graded", "breaking"])
def test_station_figure_stays_laid_out_as_Dr_crosses_0_on_a_rendered_page(scene: str) -> None:
    doc = _RenderedDoc()
    with set_curdoc(doc):
        ex = Explorer(query=f"scene={scene}")
        ex.template().server_doc(doc)
        sc = ex.scenes[scene]
        fig = sc.diffusion.figure
        moved: list[tuple[str, str]] = []

        def record(event: Any) -> None:
            if isinstance(event, ModelChangedEvent) and isinstance(event.model, LayoutDOM):
                if event.attr in LAYOUT:
                    moved.append((type(event.model).__name__, event.attr))

        doc.on_change(record)
        assert fig.visible and not sc.diffusion.span.visible
        for Dr, drawn in ((0.001, True), (0.0, False), (0.001, True), (0.002, True)):
            sc.controls.Dr = Dr
            assert not sc.alert.visible, sc.alert.object
            assert fig.visible and sc.diffusion.span.visible is drawn, Dr
            assert (len(sc.diffusion.src_dr.data["phi"]) > 0) is drawn, Dr
        assert not moved, moved
        assert sc.diffusion.pane.visible and sc.diffusion.pane.object is fig
