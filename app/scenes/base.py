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
stale, and refreshes when it is shown again; within the shown scene, a figure scrolled out
of the window is not redrawn until it comes back: :meth:`Scene.set_in_view`,
:meth:`Scene.shows`, :meth:`Scene.gate`), turns any ``ValueError`` raised by
``segcore`` into a visible alert naming the parameter and its range (the previous plots stay
on screen and the session keeps its state), and times every update.
"""

from __future__ import annotations

import logging
import time
from collections import deque
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from typing import Any, ClassVar

import panel as pn
import param

from segcore.params import Param, Problem

from ..controls import Controls
from ..debounce import Debounce, in_session
from ..figures import caption, legends_outside, style_figures
from ..params import APP_PARAMETERS
from ..safe import escape_text
from ..tuning import LiveSlider

__all__ = [
    "Scene",
    "slider",
    "selector",
    "link_profile_widgets",
    "profile_sliders",
    "PROFILE_OF",
    "pin_buttons",
    "alert_pane",
]

log = logging.getLogger(__name__)

_NO_PRESET = "— choose a figure —"

#: Milliseconds after the last update at which summary tables and text are set.
TEXT_DELAY_MS = 120
#: A browser change this long after the previous one (not within a drag or a held key's
#: repeats) is drawn at once, while Panel handles its message; within a burst the refresh
#: is deferred and merges what arrives meanwhile (:meth:`Scene._defer_refresh`).
PROMPT_AFTER_S = 0.1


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


def profile_sliders(controls: param.Parameterized) -> dict[str, Any]:
    """The sliders of α and β, each enabled only for its profile (:func:`link_profile_widgets`)."""
    widgets = {"alpha": slider(controls, "alpha"), "beta": slider(controls, "beta")}
    link_profile_widgets(controls, widgets)
    return widgets


def alert_pane(alert_type: str) -> pn.pane.Alert:
    """A hidden alert across the page; its text is set escaped, without mathematics."""
    return pn.pane.Alert(
        "",
        alert_type=alert_type,
        visible=False,
        sizing_mode="stretch_width",
        margin=(5, 10),
        disable_math=True,
    )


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
    #: The scene's own parameters mirrored in the URL (key ``<slug>.<name>``).
    url_parameters: ClassVar[tuple[str, ...]] = ()
    #: The declarations of the scene's own parameters (``explorer/<slug>`` in segcore.params).
    own_params: ClassVar[Problem | None] = None
    #: label → {parameter: value}; a name the scene declares itself is the scene's own
    #: parameter (``Sr`` of the shear box), any other name a shared control.
    presets: ClassVar[dict[str, dict[str, Any]]] = {}
    #: Markdown (with $$…$$ mathematics) shown above the plots.
    explanation: ClassVar[str] = ""
    #: Whether the scene redraws only the figures in view (:meth:`gate`, :meth:`shows`);
    #: the page then reports them (:meth:`set_in_view`).
    gates_view: ClassVar[bool] = False

    def __init__(self, controls: Controls | None = None, **params: Any) -> None:
        super().__init__(**params)
        self.controls = controls if controls is not None else Controls()
        self.active = False
        self.stale: set[str] = set(self.watch) | set(self.local_watch) | {"*"}
        self.update_times_ms: deque[float] = deque(maxlen=500)
        self.n_updates = 0
        self.figures: list[Any] = []
        self.alert = alert_pane("danger")
        self.preset = pn.widgets.Select(
            **caption(pn.widgets.Select, "Reproduce a figure of the paper"),
            options=[_NO_PRESET, *self.presets],
            value=_NO_PRESET,
            sizing_mode="stretch_width",
        )
        self.preset.param.watch(self._on_preset, "value")
        self._holding = False
        self._refresh_doc: Any = None
        self._refresh_end = 0.0
        self._browser_change = 0.0  # time.monotonic() of the last change from the browser
        #: True at load and from a preset until the next successful update: figures refit
        #: their axes (FittedRange.fit's ``force``) …
        self.reframe = True
        #: … with room to move until the first successful update (the first slider steps
        #: after a page load then leave the axes, and the primary canvas, alone); exactly,
        #: as in the paper, after a preset or a change of structure
        self.frame_room = True
        self._text_pending: dict[int, tuple[Any, str]] = {}
        self._text_later = Debounce(self._flush_text, TEXT_DELAY_MS)
        #: ids of the figures in the browser's window; None: not known (draw every figure)
        self.in_view: frozenset[str] | None = None
        #: per group of figures, the changes it has not drawn while out of view (:meth:`gate`)
        self._missed: dict[str, set[str]] = {}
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

    # -- figures in view -------------------------------------------------------------------
    def shows(self, *figures: Any) -> bool:
        """Whether any of ``figures`` is in the browser's window (True when not known).

        The page reports the figures in view (:class:`~app.page.PageBridge`); outside a
        browser (tests, scripts, exports) every figure counts as shown.
        """
        return self.in_view is None or any(f.id in self.in_view for f in figures)

    def gate(self, group: str, figures: Iterable[Any], changed: set[str]) -> set[str]:
        """The changes the figures of ``group`` must draw now: empty while none is in view.

        ``changed`` is kept for the group while it is out of view and returned, with every
        other change it missed, once it is shown again.
        """
        missed = self._missed.setdefault(group, set())
        missed |= changed
        if not self.shows(*figures):
            return set()
        out, self._missed[group] = set(missed), set()
        return out

    def set_in_view(self, ids: frozenset[str] | None) -> None:
        """The browser's window now shows the figures ``ids`` (None: assume all of them).

        A figure that comes into view is brought up to date at once (one update, with
        ``"view"`` in its changes); one that leaves it is simply no longer redrawn.
        """
        old, self.in_view = self.in_view, ids
        # a figure held back before is due when it comes into view (or every figure is, with
        # no report); while the scene is hidden, it is drawn when the scene is shown again
        appeared = old is not None and (ids is None or bool(ids - old))
        if appeared and self.gates_view:
            self.stale.add("view")
            if self.active and not self._holding:
                self.refresh(self.stale)

    @contextmanager
    def _drawing_all(self) -> Iterator[None]:
        """Within the block, every figure counts as in view."""
        ids, self.in_view = self.in_view, None
        try:
            yield
        finally:
            self.in_view = ids

    def draw_all(self) -> None:
        """Bring every figure up to date, in view or not (before an export or a pin)."""
        if self.in_view is not None and self.active:
            with self._drawing_all():
                self.refresh(self.stale | {"view"})

    def _on_change(self, *events: param.parameterized.Event) -> None:
        names = {e.name for e in events}
        self.stale |= names
        if self.active and not self._holding and not (pn.state.busy and self._defer_refresh()):
            self.refresh(self.stale)

    def _defer_refresh(self) -> bool:
        """Coalesce changes from the browser: one refresh, later, with the newest values.

        Called while Panel processes a browser message (``pn.state.busy``).  The first
        change after a quiet spell (:data:`PROMPT_AFTER_S`: an arrow-key step, a drag's
        first move) is drawn at once: False, the caller refreshes now, in the handling of
        its message.  Within a burst the refresh is deferred: to the next tick, or as long
        as the last update took, so the messages received meanwhile only record what
        moved and are merged into it (superseded values are never computed).  False
        outside a server session (the caller refreshes at once).
        """
        doc = pn.state.curdoc
        if doc is None or getattr(doc, "session_context", None) is None:
            return False
        now = time.monotonic()
        quiet = now - self._browser_change >= PROMPT_AFTER_S
        self._browser_change = now
        if self._refresh_doc is None:
            cost = self.update_times_ms[-1] / 1e3 if self.update_times_ms else 0.0
            wait = self._refresh_end + cost - now
            if quiet and wait <= 0.001:
                return False
            self._refresh_doc = doc
            if wait > 0.001:
                doc.add_timeout_callback(self._deferred_refresh, int(wait * 1e3) + 1)
            else:
                doc.add_next_tick_callback(self._deferred_refresh)
        return True

    def _deferred_refresh(self) -> None:
        doc, self._refresh_doc = self._refresh_doc, None
        if self.active and self.stale:
            in_session(doc, self.refresh, self.stale)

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
                self.check_own()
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
            self._refresh_end = time.monotonic()
        self.stale = set()
        self.reframe = self.frame_room = False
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
        if not self._text_later.poke():  # outside a server session: at once
            if pane.object != text:
                pane.object = text
            return
        self._text_pending[id(pane)] = (pane, text)

    def _flush_text(self) -> None:
        """The deferred part of :meth:`set_text`: apply the pending texts in one message."""
        pending, self._text_pending = self._text_pending, {}
        with pn.io.hold():
            for pane, text in pending.values():
                if pane.object != text:
                    pane.object = text

    def show_error(self, message: str) -> None:
        """Show ``message`` (escaped: it may echo input) in the scene's alert."""
        text = escape_text(message, 300)
        self.alert.object = f"**Invalid input.** {text}. The plots show the last valid state."
        self.alert.visible = True

    def _on_style(self, *events: param.parameterized.Event) -> None:
        style_figures(self.figures, projector=self.controls.projector, svg=self.controls.svg)
        for layer in getattr(self, "line_layers", ()):
            layer.set_scale(1.35 if self.controls.projector else 1.0)

    @classmethod
    def declaration(cls, name: str) -> Param:
        """The declaration of the scene's own parameter ``name``."""
        if cls.own_params is not None and name in cls.own_params.names:
            return cls.own_params[name]
        if name in APP_PARAMETERS:
            return APP_PARAMETERS[name]
        raise KeyError(f"{cls.__name__} declares no parameter {name!r}")

    @classmethod
    def own_names(cls) -> tuple[str, ...]:
        """The names of the scene's own declared parameters (declaration order)."""
        return cls.own_params.names if cls.own_params is not None else ()

    def own_key(self) -> tuple[Any, ...]:
        """The scene's own declared values in declaration order (a cache key).

        Numbers are rounded to 12 significant digits, so float noise does not split keys.
        """
        out = []
        for name in self.own_names():
            v = getattr(self, name)
            out.append(float(f"{v:.12g}") if isinstance(v, float) else v)
        return tuple(out)

    def check_own(self) -> None:
        """Validate the scene's own values against their declarations.

        Raises ``ValueError`` naming the parameter and its declared range: the widgets have
        no hard bounds, so this keeps a typed value (``n = 10⁹`` cells) from starting a
        computation of unbounded cost.
        """
        if self.own_params is not None:
            self.own_params.values(**{n: getattr(self, n) for n in self.own_params.names})

    def split_preset(self, values: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
        """``(controls, own)`` values of a preset: the scene's own names go to the scene."""
        own_names = set(self.own_names()) | set(self.url_parameters) | set(self.local_watch)
        own_names |= set(self.param) - {"name"}  # any parameter of the scene itself
        own = {k: v for k, v in values.items() if k in own_names}
        ctrl = {k: v for k, v in values.items() if k not in own}
        unknown = [k for k in ctrl if k not in self.controls.param]
        if unknown:
            raise KeyError(f"{type(self).__name__} preset sets unknown parameters {unknown}")
        return ctrl, own

    def apply_preset(self, label: str) -> None:
        """Set all parameters of a preset at once (one update).

        A name the scene declares itself sets the scene's own parameter, whatever the
        controls hold under the same name (the shear box's ``Sr`` is not the global ``Sr``).
        """
        ctrl, local = self.split_preset(dict(self.presets[label]))
        self._holding = True
        self.reframe, self.frame_room = True, False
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
