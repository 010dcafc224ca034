"""A closed session's explorer is freed (issue: RSS after many open/close cycles).

Panel's ``EditableFloatSlider`` registers a JS callback on its own text box with the slider
as an argument; ``panel.links.Callback.registry`` holds that weakly keyed entry, whose value
leads back to its key, so it never dies, and it kept every closed session's explorer alive
(``benchmarks/bench_load.py``: RSS grew 1.26× over 100 cycles).  ``app.serving`` releases
the entries when the session ends.
"""

from __future__ import annotations

import gc
import weakref
from types import SimpleNamespace
from typing import Any

from panel.io.state import set_curdoc
from panel.links import Callback

from app.serving import release_js_callbacks
from app.shell import Explorer
from tests.app.fakes import FakeServerDoc

_REQUEST = SimpleNamespace(arguments={}, headers={}, cookies={})


class _SessionDoc(FakeServerDoc):
    """A served document whose session has no HTTP request (Panel makes an empty location)."""

    @property
    def session_context(self) -> Any:
        return SimpleNamespace(request=_REQUEST, id="test-session")


def _page_roots(tmpl: Any) -> list[Any]:
    return [*tmpl.main, *tmpl.sidebar, *tmpl.header, *tmpl.modal]


def test_the_registry_holds_the_pages_sliders_until_released() -> None:
    ex = Explorer()
    tmpl = ex.template()
    held = [c for r in _page_roots(tmpl) for c in r.select() if c in Callback.registry]
    assert held, "the page registers no JS callback: the release has nothing to do"
    assert release_js_callbacks(_page_roots(tmpl)) == len(held)
    assert not [c for r in _page_roots(tmpl) for c in r.select() if c in Callback.registry]


def _end_session(doc: Any) -> None:
    """Run the document's session-destroyed callbacks, as the server does."""
    for cb in list(doc.session_destroyed_callbacks):
        try:
            cb(None)
        except Exception:  # Panel's own hooks want a real session context
            pass


def test_an_ended_session_frees_its_explorer() -> None:
    doc = _SessionDoc()
    with set_curdoc(doc):
        ex = Explorer(query="")
        ex.template()
    alive = weakref.ref(ex)
    _end_session(doc)
    del ex, doc
    gc.collect()
    assert alive() is None, "the explorer of an ended session is still alive"
