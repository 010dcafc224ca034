"""Slider drags: a coarse picture while a slider moves, the full one once it pauses.

Shared by the scenes of the exact solutions that draw a raster (Gajjar & Gray 2014, part 2
§§5–6; Gajjar et al. 2016, part 4): updates arriving less than :data:`DRAG_INTERVAL` apart
inside a server session are taken to be a drag; a timeout :data:`REFINE_DELAY_MS` later
redraws at full resolution, and waits on while the updates keep coming.
"""

from __future__ import annotations

import time
from typing import Any

import panel as pn

__all__ = ["DRAG_INTERVAL", "REFINE_DELAY_MS", "DragRefine"]

#: Seconds between two updates below which the scene is taken to be dragged.
DRAG_INTERVAL = 0.3
#: Milliseconds after the last drag update at which the full picture is drawn.
REFINE_DELAY_MS = 350


class DragRefine:
    """Drag detection and the deferred full redraw, mixed into a :class:`~.base.Scene`.

    The scene calls :meth:`_init_drag` once it is built, :meth:`_drag_update` at the start
    of each update, and implements :meth:`_refined` (what the full redraw does).
    """

    _last_update_time: float
    _refine_pending: bool
    _refine_doc: Any
    #: None: detect a drag (rapid updates inside a server); True/False: force it
    force_drag: bool | None
    #: False: never take the coarse path (benchmarks of the full path)
    fast_path: bool

    def _init_drag(self) -> None:
        """No update seen yet, no redraw scheduled."""
        self._last_update_time = 0.0
        self._refine_pending = False
        self._refine_doc = None
        self.force_drag = None
        self.fast_path = True

    def _drag_update(self) -> bool:
        """Note an update; True if it is part of a drag (in a server, or forced).

        Schedules the full redraw (:meth:`_refine`) for when the drag pauses.
        """
        now = time.monotonic()
        rapid = now - self._last_update_time < DRAG_INTERVAL
        self._last_update_time = now
        if self.force_drag is not None:
            return self.force_drag
        doc = pn.state.curdoc
        if not (self.fast_path and rapid and doc is not None and doc.session_context is not None):
            return False
        if not self._refine_pending:
            self._refine_pending = True
            self._refine_doc = doc
            doc.add_timeout_callback(self._refine, REFINE_DELAY_MS)
        return True

    def _refine(self) -> None:
        """Timeout callback: the full redraw (:meth:`_refined`) once the drag has paused."""
        doc = self._refine_doc
        self._refine_pending = False
        if time.monotonic() - self._last_update_time < DRAG_INTERVAL:
            self._refine_pending = True  # still dragging: look again later
            doc.add_timeout_callback(self._refine, REFINE_DELAY_MS)
            return
        self._refined(doc)

    def _refined(self, doc: Any) -> None:
        """Draw the full picture in the session of ``doc`` (a scene's own)."""
        raise NotImplementedError
