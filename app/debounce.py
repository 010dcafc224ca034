"""Deferred actions of a server session: run once the calls pause.

While a slider is dragged the explorer defers what costs the browser a layout or a history
entry (the scenes' tables and text, the address bar) to one call after the drag pauses.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import panel as pn

__all__ = ["Debounce", "in_session"]


def in_session(doc: Any, fn: Callable[..., Any], *args: Any) -> Any:
    """``fn(*args)`` with ``doc`` as Panel's current document; its result.

    A timeout or next-tick callback of a session runs outside Panel's handling of that
    session's messages: with ``doc`` set, ``pn.io.hold()`` and Panel see the right session
    (the changes then reach the browser in one message).
    """
    from panel.io.state import set_curdoc

    with set_curdoc(doc):
        return fn(*args)


class Debounce:
    """Runs ``action`` ``delay_ms`` after the last :meth:`poke` of a server session.

    One timeout is pending at a time; when it fires early (pokes kept coming) it waits on
    for the rest of the delay.  ``action`` runs with the session's document as the current
    one (so that ``pn.io.hold()`` and Panel see that session).
    """

    def __init__(self, action: Callable[[], None], delay_ms: int) -> None:
        self.action = action
        self.delay_ms = delay_ms
        self._doc: Any = None
        self._due = 0.0

    def poke(self) -> bool:
        """Schedule ``action``; False (nothing scheduled) outside a server session."""
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:
            return False
        self._due = time.monotonic() + self.delay_ms / 1e3
        if self._doc is None:
            self._doc = doc
            doc.add_timeout_callback(self._on_timeout, self.delay_ms)
        return True

    def _on_timeout(self) -> None:
        """Timeout callback: ``action`` now, or later if a poke came meanwhile."""
        doc = self._doc
        wait = self._due - time.monotonic()
        if wait > 0.005:  # the calls go on (a slider is still dragged)
            doc.add_timeout_callback(self._on_timeout, int(wait * 1e3) + 1)
            return
        self._doc = None
        in_session(doc, self.action)
