"""Drag and release from the browser's own signal (``app/scenes/drag.py``).

Bokeh's slider sends ``value`` while its handle moves and ``value_throttled`` when it is let
go (an arrow key sends both, one after the other).  The messages are fed through Panel's
path for browser changes (``tests.app.fakes.browser_drag``/``browser_release``) on a document
that claims a server session; its queued callbacks are run as the loop would.
"""

from __future__ import annotations

import numpy as np
from panel.io.state import set_curdoc

from app.controls import Controls
from app.scenes.homogeneous import HomogeneousScene
from tests.app.fakes import FakeServerDoc, browser_drag, browser_release, run_loop, slider_of


def _scene() -> HomogeneousScene:
    s = HomogeneousScene(Controls())
    s.controls.param.update(gamma=0.9, Sr=0.5)
    s.activate()
    return s


def _shape(s: HomogeneousScene) -> tuple[int, int]:
    return tuple(np.shape(s.field_xz.values))  # type: ignore[return-value]


def _refines(s: HomogeneousScene, doc: FakeServerDoc) -> list:
    return [cb for cb in doc.timeouts if getattr(cb, "func", None) == s._refined]


def test_an_arrow_key_step_is_drawn_once_in_full() -> None:
    s = _scene()
    full = _shape(s)
    doc = FakeServerDoc()
    with set_curdoc(doc):
        w = slider_of(s, s.controls, "phi0")
        n = s.n_updates
        browser_drag(w, 0.505)  # the key's value, then its value_throttled
        run_loop(doc)
        browser_release(w)
        assert not _refines(s, doc)  # nothing coarse to refine
        run_loop(doc)
    assert _shape(s) == full and s.n_updates == n + 1


def test_a_drag_is_coarse_until_its_release() -> None:
    s = _scene()
    full = _shape(s)
    doc = FakeServerDoc()
    with set_curdoc(doc):
        w = slider_of(s, s.controls, "phi0")
        browser_drag(w, 0.51)
        run_loop(doc)
        assert _shape(s) == full  # the first move: an arrow key looks the same
        for v in (0.52, 0.53):
            browser_drag(w, v)
            run_loop(doc)
            assert _shape(s) == (full[0] // 2, full[1] // 2)
        browser_release(w)
        assert len(_refines(s, doc)) == 1
        run_loop(doc)
        assert _shape(s) == full
        # the next gesture starts afresh: its first move is full again
        browser_drag(w, 0.54)
        run_loop(doc)
        assert _shape(s) == full
    assert s.controls.phi0 == 0.54


def test_values_set_from_python_are_never_a_drag() -> None:
    s = _scene()
    full = _shape(s)
    doc = FakeServerDoc()
    with set_curdoc(doc):
        slider_of(s, s.controls, "phi0")
        for v in (0.51, 0.52, 0.53):  # a preset, the address, a typed value
            s.controls.phi0 = v
            assert _shape(s) == full
        assert not _refines(s, doc)


def test_outside_a_server_every_picture_is_full() -> None:
    s = _scene()
    full = _shape(s)
    w = slider_of(s, s.controls, "phi0")
    for v in (0.51, 0.52, 0.53):
        browser_drag(w, v)
        assert _shape(s) == full


def test_sliders_of_an_earlier_sidebar_do_not_end_the_drag() -> None:
    """The sidebar is built anew each time the scene is shown; the old sliders still follow
    the parameters (their value_throttled too), which must not count as a release."""
    s = _scene()
    full = _shape(s)
    s.sidebar()
    s.sidebar()  # shown three times: two stale copies of every slider
    doc = FakeServerDoc()
    with set_curdoc(doc):
        w = slider_of(s, s.controls, "phi0")
        for v in (0.51, 0.52, 0.53):
            browser_drag(w, v)
            run_loop(doc)
        assert _shape(s) == (full[0] // 2, full[1] // 2)
        assert not _refines(s, doc)
        browser_release(w)
        run_loop(doc)
    assert _shape(s) == full
