"""The scene contract of the explorer.

A :class:`Scene` is a ``pn.viewable.Viewer`` built once per session from the shared
:class:`~app.controls.Controls`.  Subclasses declare

- ``watch``: the control parameters they depend on;
- ``_build()``: create their figures, ``ColumnDataSource`` objects and widgets **once**;
- ``update(changed)``: push new data into the existing sources (``changed`` is the set of
  parameter names that moved, so cheap partial updates are possible);
- ``presets``: label → parameter values (control or scene parameters) reproducing a figure;
- ``sidebar()`` and ``main()``: the widgets for the sidebar and the scene body.

The base class gates computation on visibility (a hidden scene only records that it is
stale, and refreshes when it is shown again), turns any ``ValueError`` raised by
``segcore`` into a visible alert naming the parameter and its range (the previous plots stay
on screen and the session keeps its state), and times every update.
"""

from __future__ import annotations

import logging
import time
from collections import deque
from collections.abc import Iterable
from typing import Any, ClassVar

import panel as pn
import param

from ..controls import Controls
from ..figures import caption, legends_outside, style_figures

__all__ = ["Scene", "slider", "selector", "link_profile_widgets", "PROFILE_OF", "pin_buttons"]

log = logging.getLogger(__name__)

_NO_PRESET = "— choose a figure —"

#: Milliseconds after the last update at which summary tables and text are set.
TEXT_DELAY_MS = 120


class PromptFloatSlider(pn.widgets.FloatSlider):
    """A ``FloatSlider`` whose browser changes reach Python on the next event-loop turn.

    Panel debounces every browser change by ``_debounce`` ms (20 in Panel 1.11, 50 in 1.9)
    before the watchers run; on a slider step that wait is a third of the whole redraw.
    Changes arriving while an update runs are still merged into one (Panel collects them
    until the pending callback has run), so a fast drag does not queue up updates.
    """

    _debounce = 0


class LiveSlider(pn.widgets.EditableFloatSlider):
    """``EditableFloatSlider`` (slider + text box) built on :class:`PromptFloatSlider`."""

    _slider_widget = PromptFloatSlider


def slider(controls: param.Parameterized, name: str, **kwargs: Any) -> pn.widgets.Widget:
    """An editable slider for a numeric parameter (redraws while dragging).

    The slider spans the parameter's ``softbounds`` (the physical range); the text box
    accepts any value, and out-of-range values are reported by the scene's alert.
    """
    p = controls.param[name]
    lo, hi = p.get_soft_bounds()
    kw: dict[str, Any] = dict(
        start=lo,
        end=hi,
        step=p.step or 0.01,
        sizing_mode="stretch_width",
        format="0[.]000",
    )
    kw.update(kwargs)
    w = LiveSlider.from_param(p, **kw)
    return w


#: Which profile each profile parameter belongs to (the others ignore it).
PROFILE_OF = {"alpha": "linear", "beta": "exponential"}


def link_profile_widgets(controls: param.Parameterized, widgets: dict[str, Any]) -> None:
    """Disable the α (β) widget unless the profile is linear (exponential), in place.

    ``widgets`` maps a parameter name of :data:`PROFILE_OF` to its widget; the widgets follow
    every later change of ``controls.profile``.
    """

    def _sync(*_: Any) -> None:
        for name, w in widgets.items():
            off = controls.profile != PROFILE_OF[name]
            if w.disabled != off:
                w.disabled = off

    _sync()
    controls.param.watch(_sync, "profile")


def pin_buttons(scene: Any) -> pn.Row:
    """The buttons "Pin" (keep the current curves for comparison) and "Clear pins".

    ``scene`` has ``pin()`` and ``clear_pins()`` (see :class:`~app.figures.PinLayer`).
    """
    pin = pn.widgets.Button(
        **caption(pn.widgets.Button, "Pin the current curves"), sizing_mode="stretch_width"
    )
    clear = pn.widgets.Button(**caption(pn.widgets.Button, "Clear pins"), width=110)
    pin.on_click(lambda *_: scene.pin())
    clear.on_click(lambda *_: scene.clear_pins())
    return pn.Row(pin, clear, sizing_mode="stretch_width")


def selector(controls: param.Parameterized, name: str, **kwargs: Any) -> pn.widgets.Widget:
    """A select widget for a ``param.Selector``."""
    return pn.widgets.Select.from_param(controls.param[name], sizing_mode="stretch_width", **kwargs)


class Scene(pn.viewable.Viewer):
    """Base class of the explorer's scenes (see the module docstring for the contract)."""

    #: Control parameters this scene depends on.
    watch: ClassVar[tuple[str, ...]] = ()
    #: The scene's own parameters that trigger :meth:`update`.
    local_watch: ClassVar[tuple[str, ...]] = ()
    #: The scene's own parameters mirrored in the URL.
    url_parameters: ClassVar[tuple[str, ...]] = ()
    #: label → {parameter: value}; a parameter of the controls or of the scene.
    presets: ClassVar[dict[str, dict[str, Any]]] = {}
    #: Markdown (with $$…$$ mathematics) shown above the plots.
    explanation: ClassVar[str] = ""

    def __init__(self, controls: Controls | None = None, **params: Any) -> None:
        super().__init__(**params)
        self.controls = controls if controls is not None else Controls()
        self.active = False
        self.stale: set[str] = set(self.watch) | set(self.local_watch) | {"*"}
        self.update_times_ms: deque[float] = deque(maxlen=500)
        self.n_updates = 0
        self.figures: list[Any] = []
        self.alert = pn.pane.Alert(
            "", alert_type="danger", visible=False, sizing_mode="stretch_width", margin=(5, 10)
        )
        self.preset = pn.widgets.Select(
            **caption(pn.widgets.Select, "Reproduce a figure of the paper"),
            options=[_NO_PRESET, *self.presets],
            value=_NO_PRESET,
            sizing_mode="stretch_width",
        )
        self.preset.param.watch(self._on_preset, "value")
        self._holding = False
        #: True from a preset until the next successful update: figures refit their axes
        self.reframe = True
        self._text_pending: dict[int, tuple[Any, str]] = {}
        self._text_doc: Any = None
        self._text_due = 0.0
        self._build()
        legends_outside(self.figures)  # no legend inside a frame, over the data
        self._on_style()
        if self.watch:
            self.controls.param.watch(self._on_change, list(self.watch))
        if self.local_watch:
            self.param.watch(self._on_change, list(self.local_watch))
        self.controls.param.watch(self._on_style, ["projector", "svg"])

    # -- to implement ------------------------------------------------------------------
    def _build(self) -> None:
        """Create figures, sources and widgets once (append figures to ``self.figures``)."""

    def update(self, changed: set[str]) -> None:
        """Push new data into the existing sources; ``changed`` names what moved."""

    def sidebar(self) -> list[Any]:
        """Widgets for the sidebar."""
        return []

    def main(self) -> Any:
        """The scene body."""
        return pn.Column()

    # -- machinery ---------------------------------------------------------------------
    def activate(self) -> None:
        """Called by the shell when the scene's tab becomes visible."""
        self.active = True
        if self.stale:
            self.refresh(self.stale)

    def deactivate(self) -> None:
        """Called by the shell when the scene's tab is hidden."""
        self.active = False

    def _on_change(self, *events: param.parameterized.Event) -> None:
        names = {e.name for e in events}
        self.stale |= names
        if self.active and not self._holding:
            self.refresh(self.stale)

    def refresh(self, changed: Iterable[str] | None = None) -> bool:
        """Recompute and push new data; show an alert instead of raising on bad input.

        Returns True on success.  On failure the previous plots stay on screen.
        """
        changed = set(self.stale if changed is None else changed)
        if "*" in changed:
            changed |= set(self.watch) | set(self.local_watch)
        t0 = time.perf_counter()
        try:
            # one combined message to the browser per update: every source of every figure
            # changes in the same render pass instead of one pass per source
            with pn.io.hold():
                self.update(changed)
        except ValueError as exc:
            self.show_error(str(exc))
            self.stale = set(changed)
            return False
        except Exception as exc:  # keep the session alive whatever happens
            log.exception("scene %s failed to update", type(self).__name__)
            self.show_error(f"internal error ({type(exc).__name__}): {exc}")
            self.stale = set(changed)
            return False
        finally:
            self.update_times_ms.append((time.perf_counter() - t0) * 1e3)
        self.stale = set()
        self.reframe = False
        self.n_updates += 1
        if self.alert.visible:
            self.alert.visible = False
        return True

    def set_text(self, pane: Any, text: str) -> None:
        """Set a Markdown pane's text once the slider is released (or the drag pauses).

        Tables and text change the page's layout, which costs the browser more than
        redrawing the figures; while a slider is dragged only the figures follow it.  In a
        server session the text is set :data:`TEXT_DELAY_MS` after the last update (in
        its own message, after the plots); outside a server (tests, scripts) at once.
        """
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:
            if pane.object != text:
                pane.object = text
            return
        self._text_pending[id(pane)] = (pane, text)
        self._text_due = time.monotonic() + TEXT_DELAY_MS / 1e3
        if self._text_doc is None:
            self._text_doc = doc
            doc.add_timeout_callback(self._flush_text, TEXT_DELAY_MS)

    def _flush_text(self) -> None:
        """Timeout callback of :meth:`set_text`: apply the pending texts in one message."""
        from panel.io.state import set_curdoc

        doc = self._text_doc
        wait = self._text_due - time.monotonic()
        if wait > 0.005:  # updates kept arriving: the drag goes on
            doc.add_timeout_callback(self._flush_text, int(wait * 1e3) + 1)
            return
        self._text_doc = None
        pending, self._text_pending = self._text_pending, {}
        with set_curdoc(doc), pn.io.hold():
            for pane, text in pending.values():
                if pane.object != text:
                    pane.object = text

    def show_error(self, message: str) -> None:
        """Show ``message`` in the scene's alert."""
        self.alert.object = f"**Invalid input.** {message}. The plots show the last valid state."
        self.alert.visible = True

    def _on_style(self, *events: param.parameterized.Event) -> None:
        style_figures(self.figures, projector=self.controls.projector, svg=self.controls.svg)
        for layer in getattr(self, "line_layers", ()):
            layer.set_scale(1.35 if self.controls.projector else 1.0)

    def apply_preset(self, label: str) -> None:
        """Set all parameters of a preset at once (one update)."""
        values = dict(self.presets[label])
        ctrl = {k: v for k, v in values.items() if k in self.controls.param}
        local = {k: v for k, v in values.items() if k not in ctrl}
        self._holding = True
        self.reframe = True
        try:
            if ctrl:
                self.controls.param.update(**ctrl)
            if local:
                self.param.update(**local)
        finally:
            self._holding = False
        if self.active:
            self.refresh(self.stale)

    def _on_preset(self, event: param.parameterized.Event) -> None:
        if event.new in self.presets:
            self.apply_preset(event.new)

    def __panel__(self) -> Any:
        return self.main()
