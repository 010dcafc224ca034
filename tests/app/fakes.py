"""Test doubles shared by the headless app tests."""

from __future__ import annotations

from typing import Any

from bokeh.document import Document


class FakeServerDoc(Document):
    """A document that claims a server session and collects its timeout and next-tick
    callbacks (the scenes then take their served path: a release redraw scheduled, not run
    at once)."""

    def __init__(self) -> None:
        super().__init__()
        self.timeouts: list[Any] = []

    @property
    def session_context(self) -> Any:
        return object()

    def add_timeout_callback(self, cb: Any, ms: int) -> Any:
        self.timeouts.append(cb)

    def add_next_tick_callback(self, cb: Any) -> Any:
        self.timeouts.append(cb)


def slider_of(scene: Any, owner: Any, name: str) -> Any:
    """The slider of parameter ``name`` of ``owner`` among the scene's watched sliders."""
    if not scene._drag_widgets:
        scene.sidebar()  # the scene's sliders are made with its sidebar
    label = owner.param[name].label
    (w,) = [w for w in scene._drag_widgets if w.name == label]
    return w


def browser_drag(widget: Any, value: float) -> None:
    """The browser moves the slider's handle to ``value``, the button still down.

    As Panel receives it from Bokeh's slider: ``value`` changes, ``value_throttled`` stays.
    """
    inner = getattr(widget, "_slider", widget)  # an editable slider's own slider
    inner._process_events({"value": value})


def browser_release(widget: Any) -> None:
    """The browser lets the handle go: ``value_throttled`` catches up with ``value``."""
    inner = getattr(widget, "_slider", widget)
    inner._process_events({"value_throttled": inner.value})


def run_loop(doc: Any, limit: int = 50) -> None:
    """Run the document's queued callbacks in order, as the event loop would (at most ``limit``)."""
    for _ in range(limit):
        if not doc.timeouts:
            return
        doc.timeouts.pop(0)()
