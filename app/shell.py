"""The explorer's shell: template, tabs, shared controls, URL sync, lazy scenes.

One :class:`Explorer` is created per browser session (``app/main.py``), so nothing mutable
is shared between sessions.  The tabs are ``dynamic``: only the visible tab is rendered in
the browser, and a scene is built the first time its tab is opened.  Hidden scenes do not
compute; they refresh when shown again (see :class:`app.scenes.base.Scene`).
"""

from __future__ import annotations

import copy
import logging
import time
from pathlib import Path
from typing import Any

import panel as pn
import param

from .controls import URL_PARAMETERS, Controls
from .export import ExportBar
from .lecture import Lecture
from .page import PageBridge
from .scenes import SCENES, SceneSpec
from .theme_css import PAGE_CSS, TABS_CSS, ExplorerDesign

__all__ = ["Explorer", "STATIC", "UrlMirror"]

log = logging.getLogger(__name__)

#: The project's static directory (logo, screenshot, css).
STATIC = Path(__file__).resolve().parent.parent / "static"

#: Page CSS (phone, projector); kept under its old name for existing imports.
PHONE_CSS = PAGE_CSS

#: The viewport of phones: lay out at the device width, not a 980 px desktop page.
META_VIEWPORT = "width=device-width, initial-scale=1"


_ABOUT = """
**segcore explorer** — exact solutions of the continuum theory of particle-size
segregation in dense granular flows (Gajjar & Gray 2014, *J. Fluid Mech.* 757;
Gajjar *et al.* 2016, *J. Fluid Mech.* 794).

Drag a slider: the plots redraw while you drag. The address bar always holds the current
parameters — *Copy link* (under *Export*) shares the view. *Export* has PNG and SVG
buttons for every plot; the CSV buttons of each scene give the data behind the plots.
*Lecture* steps through the thesis (← / → keys).
"""


#: Milliseconds after the last change at which the address bar follows the parameters.
URL_DELAY_MS = 250


class UrlMirror:
    """The URL side of some parameters of ``target``, written once a slider pauses.

    ``pn.state.location.sync`` rewrites the address bar on every change; while a slider is
    dragged that is one extra message and one history update per step.  The mirror is a
    ``Parameterized`` with copies of the target's parameters (same types and bounds, so a
    malformed URL value is rejected exactly as by the target): the location is synced with
    the mirror, a URL value reaches the target at once, and the target's values reach the
    mirror (hence the URL) :data:`URL_DELAY_MS` after the last change in a server session,
    at once outside one.
    """

    def __init__(self, target: param.Parameterized, names: tuple[str, ...] | list[str]) -> None:
        self.target = target
        self.names = tuple(names)
        cls = type(
            f"{type(target).__name__}URL",
            (param.Parameterized,),
            {n: copy.copy(type(target).param[n]) for n in self.names},
        )
        self.mirror = cls(**{n: getattr(target, n) for n in self.names})
        self._doc: Any = None
        self._due = 0.0
        self.mirror.param.watch(self._to_target, list(self.names))
        target.param.watch(self._to_mirror, list(self.names))

    def _to_target(self, *events: param.parameterized.Event) -> None:
        values = {e.name: e.new for e in events if getattr(self.target, e.name) != e.new}
        if values:
            self.target.param.update(**values)

    def _to_mirror(self, *_: param.parameterized.Event) -> None:
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:
            self.flush()
            return
        self._due = time.monotonic() + URL_DELAY_MS / 1e3
        if self._doc is None:
            self._doc = doc
            doc.add_timeout_callback(self._on_timeout, URL_DELAY_MS)

    def _on_timeout(self) -> None:
        from panel.io.state import set_curdoc

        doc = self._doc
        wait = self._due - time.monotonic()
        if wait > 0.005:  # the drag goes on
            doc.add_timeout_callback(self._on_timeout, int(wait * 1e3) + 1)
            return
        self._doc = None
        with set_curdoc(doc):
            self.flush()

    def flush(self) -> None:
        """Copy the target's current values to the mirror (and so to the URL)."""
        values = {n: getattr(self.target, n) for n in self.names}
        changed = {n: v for n, v in values.items() if getattr(self.mirror, n) != v}
        if changed:
            self.mirror.param.update(**changed)


class Explorer(param.Parameterized):
    """The whole explorer for one session."""

    scene = param.Selector(default=SCENES[0].slug, objects=[s.slug for s in SCENES])

    def __init__(self, specs: list[SceneSpec] | None = None, **params: Any) -> None:
        self.specs = list(SCENES if specs is None else specs)
        self.param.scene.objects = [s.slug for s in self.specs]
        if "scene" not in params:
            params["scene"] = self.specs[0].slug
        super().__init__(**params)
        self.controls = Controls()
        self.scenes: dict[str, Any] = {}
        self.failed: dict[str, str] = {}
        self._holders = {
            s.slug: pn.Column(sizing_mode="stretch_width", name=s.slug) for s in self.specs
        }
        self.tabs = pn.Tabs(
            *[(s.title, self._holders[s.slug]) for s in self.specs],
            dynamic=True,
            sizing_mode="stretch_width",
            margin=(0, 0),
            stylesheets=[TABS_CSS],  # headers wrap: every scene stays in sight
        )
        self.sidebar_box = pn.Column(sizing_mode="stretch_width", margin=0)
        self.display_box = pn.Card(
            pn.widgets.Checkbox.from_param(self.controls.param.projector),
            pn.widgets.Checkbox.from_param(self.controls.param.svg),
            title="Display",
            collapsed=False,
            sizing_mode="stretch_width",
        )
        self.about = pn.pane.Markdown(
            _ABOUT, sizing_mode="stretch_width", styles={"font-size": "0.92em"}
        )
        self.url_alert = pn.pane.Alert(
            "", alert_type="warning", visible=False, sizing_mode="stretch_width", margin=(5, 10)
        )
        self._current: str | None = None
        self.tabs.param.watch(self._on_tab, "active")
        self.param.watch(self._on_scene, "scene")
        self._sync_url()
        self.show(self.scene)

    # -- URL ---------------------------------------------------------------------------
    def _sync_url(self) -> None:
        loc = pn.state.location
        if loc is None:
            return
        self.url_mirror = UrlMirror(self.controls, URL_PARAMETERS)
        mirror = self.url_mirror.mirror
        try:
            loc.sync(
                mirror,
                {p: p for p in URL_PARAMETERS},
                on_error=lambda values: self.apply_url_values(mirror, values),
            )
        except Exception as exc:  # a malformed query must not kill the session
            log.warning("could not apply URL parameters: %s", exc)
        try:
            loc.sync(self, {"scene": "scene"})
        except Exception as exc:
            log.warning("could not apply URL scene: %s", exc)

    def apply_url_values(self, target: param.Parameterized, values: dict[str, Any]) -> list[str]:
        """Apply URL values one by one (after a failed batch); report the rejected ones.

        Returns the messages shown in the warning above the tabs (empty if all applied).
        """
        bad = []
        for name, value in values.items():
            try:
                setattr(target, name, value)
            except Exception as exc:
                bad.append(f"`{name}={value!r}` ({exc})")
        if bad:
            self.url_alert.object = "**Ignored URL parameters:** " + "; ".join(bad)
            self.url_alert.visible = True
        return bad

    # -- scenes ------------------------------------------------------------------------
    def _spec(self, slug: str) -> SceneSpec:
        return next(s for s in self.specs if s.slug == slug)

    def ensure(self, slug: str) -> Any | None:
        """Build the scene ``slug`` if needed; None (and an alert in its tab) on failure."""
        if slug in self.scenes:
            return self.scenes[slug]
        if slug in self.failed:
            return None
        holder = self._holders[slug]
        try:
            scene = self._spec(slug).load()(self.controls)
        except Exception as exc:
            log.exception("scene %s could not be built", slug)
            self.failed[slug] = f"{type(exc).__name__}: {exc}"
            holder.objects = [
                pn.pane.Alert(
                    f"**This scene could not be loaded.** {self.failed[slug]}",
                    alert_type="danger",
                    sizing_mode="stretch_width",
                )
            ]
            return None
        self.scenes[slug] = scene
        loc = pn.state.location
        if loc is not None and getattr(scene, "url_parameters", ()):
            mirror = UrlMirror(scene, scene.url_parameters).mirror
            try:
                loc.sync(
                    mirror,
                    {p: p for p in scene.url_parameters},
                    on_error=lambda values: self.apply_url_values(mirror, values),
                )
            except Exception as exc:
                log.warning("could not apply URL parameters of %s: %s", slug, exc)
        holder.objects = [scene]
        return scene

    def show(self, slug: str) -> None:
        """Make ``slug`` the visible scene: only it computes."""
        if self._current == slug and slug in self.scenes:
            return
        old = self.scenes.get(self._current) if self._current else None
        if old is not None and hasattr(old, "deactivate"):
            old.deactivate()
        self._current = slug
        idx = [s.slug for s in self.specs].index(slug)
        if self.tabs.active != idx:
            self.tabs.active = idx
        scene = self.ensure(slug)
        side = list(scene.sidebar()) if scene is not None and hasattr(scene, "sidebar") else []
        self.sidebar_box.objects = side
        if scene is not None and hasattr(scene, "activate"):
            scene.activate()
        if self.scene != slug:
            self.scene = slug

    def _on_tab(self, event: param.parameterized.Event) -> None:
        self.show(self.specs[event.new].slug)

    def _on_scene(self, event: param.parameterized.Event) -> None:
        self.show(event.new)

    # -- page --------------------------------------------------------------------------
    def template(self) -> pn.template.BaseTemplate:
        """The page: a responsive BootstrapTemplate (☰ hides the sidebar; phones open on plots).

        Also builds the page's helpers: :attr:`bridge` (projector class, lecture keys),
        :attr:`export_bar` (PNG/SVG/copy link) and :attr:`lecture` (opened from
        ``?lecture=N``).
        """
        logo = STATIC / "logo.svg"
        agent = ""
        try:
            agent = str(pn.state.headers.get("User-Agent", "")) if pn.state.curdoc else ""
        except Exception:  # no request (tests, scripts)
            agent = ""
        self.bridge = PageBridge(projector=self.controls.projector)
        self.controls.param.watch(self._on_projector, "projector")
        self.export_bar = ExportBar(self)
        self.lecture = Lecture(self, self.bridge)
        self.lecture.start_from_url()
        tmpl = pn.template.BootstrapTemplate(
            title="segcore explorer · particle-size segregation",
            sidebar=[
                self.lecture.start,
                self.sidebar_box,
                self.display_box,
                self.export_bar.card,
                self.about,
            ],
            main=[
                pn.Column(
                    self.url_alert,
                    self.lecture.panel,
                    self.tabs,
                    self.bridge,
                    sizing_mode="stretch_width",
                )
            ],
            header_background="#7a3410",
            sidebar_width=330,
            logo=str(logo) if logo.exists() else "",
            favicon=str(logo) if logo.exists() else "",
            collapsed_sidebar="Mobi" in agent,  # phones open on the plots; ☰ shows the controls
            meta_viewport=META_VIEWPORT,
            design=ExplorerDesign,
        )
        tmpl.config.raw_css.append(PAGE_CSS)
        return tmpl

    def _on_projector(self, event: param.parameterized.Event) -> None:
        self.bridge.projector = bool(event.new)
