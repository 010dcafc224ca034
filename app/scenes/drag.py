"""Slider drags: a coarse picture while a slider is dragged, the full one on its release.

Shared by the scenes of the exact solutions that draw a raster (Gajjar & Gray 2014, part 2
§§5–6; Gajjar et al. 2016, part 4).  Nothing is guessed from the spacing of the updates:
the browser says when a drag ends.  While a handle is dragged, a Panel slider's ``value``
follows it and its ``value_throttled`` (Bokeh's ``Slider.value_throttled``) stays where the
drag began; on the release (the mouse button let go, or just after an arrow-key step, which
sends both) ``value_throttled`` catches up.  So, for an update of a scene in a server
session:

- no slider of the scene lags (a typed value, a preset, the address): the full picture;
- a slider lags and none did at the previous update: the first step of a gesture, an
  arrow key's or a drag's first move, also the full picture;
- a slider still lags: the drag goes on, the coarse picture (:meth:`DragRefine._drag_update`
  returns True);
- a slider's ``value_throttled`` changes (:meth:`DragRefine._released`): if the last picture
  was coarse, the full one is drawn (:meth:`DragRefine._refined`) on the next turn of the
  session's event loop.

Outside a server (tests, scripts, the benchmarks of the full path) the picture is always
full.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import panel as pn

__all__ = ["DragRefine", "lagging"]


def lagging(widgets: list[Any]) -> bool:
    """Whether a slider among ``widgets`` is being dragged (its ``value_throttled`` lags)."""
    return any(w.value_throttled != w.value for w in widgets)


class DragRefine:
    """Drag detection and the full redraw on release, mixed into a :class:`~.base.Scene`.

    The scene calls :meth:`_init_drag` once it is built, passes its sidebar's widgets
    through :meth:`drag_sliders`, calls :meth:`_drag_update` at the start of each update,
    and implements :meth:`_refined` (what the full redraw does).
    """

    _drag_widgets: list[Any]
    #: a slider lagged at the previous update (the gesture's first step is drawn in full)
    _gesture: bool
    #: the session whose last picture is coarse (None: the last picture is full)
    _coarse_doc: Any
    #: None: the browser's drag state; True/False: force it (tests, benchmarks)
    force_drag: bool | None
    #: False: never take the coarse path (benchmarks of the full path)
    fast_path: bool

    def _init_drag(self) -> None:
        """No slider watched yet, no drag under way."""
        self._drag_widgets = []
        self._gesture = False
        self._coarse_doc = None
        self.force_drag = None
        self.fast_path = True

    def drag_sliders(self, widgets: list[Any]) -> list[Any]:
        """Watch the releases of the sliders among ``widgets`` (a sidebar); returns ``widgets``.

        Called each time the sidebar is built: the sliders of the new sidebar replace those
        of the last one.
        """
        found = [
            w for w in widgets if isinstance(w, pn.widgets.Widget) and "value_throttled" in w.param
        ]
        for w in found:
            w.param.watch(self._released, "value_throttled")
        self._drag_widgets = found
        return widgets

    def _drag_update(self) -> bool:
        """Note an update; True if it is drawn coarse (a drag goes on, or forced)."""
        if self.force_drag is not None:
            return self.force_drag
        doc = pn.state.curdoc
        served = self.fast_path and doc is not None and doc.session_context is not None
        drag = served and lagging(self._drag_widgets)
        first = drag and not self._gesture
        self._gesture = drag
        if not drag or first:
            self._coarse_doc = None
            return False
        self._coarse_doc = doc
        return True

    def _released(self, event: Any) -> None:
        """A slider's ``value_throttled`` changed: the full picture if the last was coarse.

        Only the sliders of the sidebar on the page count: those of an earlier build of it
        still follow the parameters (their ``value_throttled`` follows every value set from
        Python), and a drag of the slider on the page changes them too.
        """
        if not any(event.obj is w for w in self._drag_widgets):
            return
        self._gesture = False
        doc, self._coarse_doc = self._coarse_doc, None
        if doc is not None:
            doc.add_next_tick_callback(partial(self._refined, doc))

    def _refined(self, doc: Any) -> None:
        """Draw the full picture in the session of ``doc`` (a scene's own)."""
        raise NotImplementedError
