"""Test doubles shared by the headless app tests."""

from __future__ import annotations

from typing import Any

from bokeh.document import Document


class FakeServerDoc(Document):
    """A document that claims a server session and collects its timeout callbacks (the
    scenes then take their served path: a release redraw scheduled, not run at once)."""

    def __init__(self) -> None:
        super().__init__()
        self.timeouts: list[Any] = []

    @property
    def session_context(self) -> Any:
        return object()

    def add_timeout_callback(self, cb: Any, ms: int) -> Any:
        self.timeouts.append(cb)
