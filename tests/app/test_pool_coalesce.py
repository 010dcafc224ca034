"""Coalesced updates: a burst of browser slider messages costs a few updates, newest wins.

The messages go through Panel's own path for browser changes (``Widget._process_events``,
which marks the server busy) on a document that claims a server session; its next-tick and
timeout callbacks are run afterwards, as the event loop would.  The final plots are compared
with those of a fresh scene set directly to the last value.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pytest
from bokeh.document import Document

from app.controls import Controls

N_MESSAGES = 2000


class _LoopDoc(Document):
    """A document that claims a server session and queues its callbacks like the loop."""

    def __init__(self) -> None:
        super().__init__()
        self.pending: list[Any] = []

    @property
    def session_context(self) -> Any:
        return object()

    def add_next_tick_callback(self, cb: Any) -> Any:
        self.pending.append(cb)

    def add_timeout_callback(self, cb: Any, ms: int) -> Any:
        self.pending.append(cb)

    def run(self, limit: int = 10_000, seconds: float = 10.0) -> int:
        """Run queued callbacks (at most ``limit``), 1 ms apart: timeouts that re-arm
        themselves (the deferred texts) get real time to pass."""
        n, t0 = 0, time.monotonic()
        while self.pending and n < limit and time.monotonic() - t0 < seconds:
            self.pending.pop(0)()
            n += 1
            if self.pending and n < limit:
                time.sleep(0.001)
        return n


def _slider_widget(scene: Any, name: str) -> Any:
    """The inner browser slider of the sidebar's editable slider for ``name``."""
    for w in scene.sidebar():
        inner = getattr(w, "_slider", None)
        if inner is not None and getattr(w, "name", "") == scene.controls.param[name].label:
            return inner
    raise AssertionError(f"no slider for {name}")


def _burst(scene: Any, widget: Any, values: np.ndarray, doc: _LoopDoc, run_every: int) -> None:
    """Browser messages of a drag, then its release (``value_throttled``, as Bokeh's slider
    sends it); the loop gets a turn every ``run_every`` messages (they queue up)."""
    from panel.io.state import set_curdoc

    with set_curdoc(doc):
        for i, v in enumerate(values):
            widget._process_events({"value": float(v)})
            if (i + 1) % run_every == 0:
                doc.run(limit=1)  # one callback per turn: the backlog keeps growing
        widget._process_events({"value_throttled": float(values[-1])})  # the release
        doc.run()


def test_2000_slider_messages_on_an_inflow_scene_cost_a_few_updates():
    from app.scenes.homogeneous import HomogeneousScene

    scene = HomogeneousScene(Controls())
    scene.activate()
    widget = _slider_widget(scene, "phi0")
    values = np.linspace(0.2, 0.7, N_MESSAGES)
    before = scene.n_updates
    _burst(scene, widget, values, _LoopDoc(), run_every=200)
    computed = scene.n_updates - before
    assert 1 <= computed <= N_MESSAGES // 200 + 1, computed
    assert scene.controls.phi0 == pytest.approx(values[-1], abs=1e-12)
    assert scene.src_marker.data["phi0"] == [scene.controls.phi0]
    assert not scene.stale
    # what is shown is what a full recomputation at the last value shows (the ξ window of
    # the inflow scenes depends on the path, so the reference is this scene, refreshed)
    shown = (np.array(scene.field_xz.values), np.array(scene.field_xi.values))
    assert scene.refresh({"*"})
    np.testing.assert_array_equal(shown[0], np.array(scene.field_xz.values))
    np.testing.assert_array_equal(shown[1], np.array(scene.field_xi.values))


def test_a_programmatic_change_still_updates_at_once():
    from panel.io.state import set_curdoc

    from app.scenes.homogeneous import HomogeneousScene

    scene = HomogeneousScene(Controls())
    scene.activate()
    n = scene.n_updates
    with set_curdoc(_LoopDoc()):
        scene.controls.phi0 = 0.55  # not a browser message: no deferral
    assert scene.n_updates == n + 1


def test_2000_slider_messages_on_a_solver_scene_submit_a_few_runs():
    from app.scenes.solver_lab import SolverLabScene

    scene = SolverLabScene(Controls(), n=100)
    scene.activate()
    assert scene.wait(60)
    widget = next(w._slider for w in scene.sidebar()
                  if getattr(w, "name", "") == scene.param.xi.label)  # fmt: skip
    gen0 = scene.runner.generation
    values = np.linspace(1.0, 6.0, N_MESSAGES)
    doc = _LoopDoc()
    _burst(scene, widget, values, doc, run_every=200)
    submitted = scene.runner.generation - gen0
    assert 1 <= submitted <= N_MESSAGES // 200 + 1, submitted
    assert scene.wait(60)
    doc.run()  # the finished run's callbacks
    assert scene.xi == pytest.approx(values[-1], abs=1e-12)
    assert scene.result["profile"]["xi"] == pytest.approx(values[-1], abs=1e-12)


def _refresh_queued(doc: _LoopDoc) -> bool:
    """Whether a deferred scene refresh waits among ``doc``'s callbacks."""
    return any(getattr(cb, "__name__", "") == "_deferred_refresh" for cb in doc.pending)


def test_a_lone_browser_step_is_drawn_at_once_and_a_burst_is_merged():
    """An arrow-key step (one message after a quiet spell) is drawn while its message is
    handled, not on a later turn of the loop; the messages right after it are merged."""
    from panel.io.state import set_curdoc

    from app.scenes.base import PROMPT_AFTER_S
    from app.scenes.homogeneous import HomogeneousScene

    scene = HomogeneousScene(Controls())
    scene.activate()
    widget = _slider_widget(scene, "phi0")
    doc = _LoopDoc()
    with set_curdoc(doc):
        n = scene.n_updates
        widget._process_events({"value": 0.505})
        assert scene.n_updates == n + 1 and not _refresh_queued(doc)  # drawn at once
        assert scene.src_marker.data["phi0"] == [0.505]
        for v in (0.51, 0.515, 0.52):  # a burst right after: deferred, merged
            widget._process_events({"value": v})
        assert scene.n_updates == n + 1 and _refresh_queued(doc)
        doc.run()
        assert scene.n_updates == n + 2 and scene.src_marker.data["phi0"] == [0.52]
        time.sleep(PROMPT_AFTER_S + 0.05)  # quiet again: the next step is drawn at once
        widget._process_events({"value": 0.525})
        assert scene.n_updates == n + 3
