"""The D_r > 0 station figure shows and hides on a rendered page (homogeneous, graded, breaking).

Once the page is rendered into a served document, Panel has put stylesheet models on each
figure; a Bokeh pane whose ``visible`` then changes copies the figure's properties into its
own parameters and failed on them ("internal error (TypeError): List parameter
'Bokeh.stylesheets' ..." in the scene's alert on the first step of D_r away from 0).  The
figure's own ``visible`` is toggled instead.  The page is rendered here as the server
renders it (``Template.server_doc``).
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import pytest
from bokeh.document import Document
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


@pytest.mark.parametrize("scene", ["homogeneous", "graded", "breaking"])
def test_station_figure_toggles_with_Dr_on_a_rendered_page(scene: str) -> None:
    doc = _RenderedDoc()
    with set_curdoc(doc):
        ex = Explorer(query=f"scene={scene}")
        ex.template().server_doc(doc)
        sc = ex.scenes[scene]
        fig = sc.diffusion.figure
        assert not fig.visible
        for Dr, shown in ((0.001, True), (0.0, False), (0.001, True), (0.002, True)):
            sc.controls.Dr = Dr
            assert not sc.alert.visible, sc.alert.object
            assert fig.visible is shown and sc.diffusion.span.visible is shown, Dr
        assert sc.diffusion.pane.visible and sc.diffusion.pane.object is fig
