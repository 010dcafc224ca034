"""The explorer's shell: template, tabs, shared controls, URL sync, lazy scenes.

One :class:`Explorer` is created per browser session (``app/main.py``), so nothing mutable
is shared between sessions.  The tabs are ``dynamic``: only the visible tab is rendered in
the browser, and a scene is built the first time its tab is opened.  Hidden scenes do not
compute; they refresh when shown again (see :class:`app.scenes.base.Scene`).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import panel as pn
import param

from .controls import DECLARATIONS, URL_PARAMETERS, Controls
from .export import ExportBar
from .lecture import Lecture
from .page import PageBridge
from .safe import escape_text
from .scenes import SCENES, SceneSpec
from .scenes.base import alert_pane
from .serving import release_on_destroy
from .theme_css import PAGE_CSS, TABS_CSS, ExplorerDesign
from .tuning import paint_fix_enabled
from .urlstate import (
    ParsedQuery,
    UrlWriter,
    encode,
    format_value,
    parse_query,
    preset_ids,
    url_key,
    warning_text,
)

__all__ = ["Explorer", "STATIC"]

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


class Explorer(param.Parameterized):
    """The whole explorer for one session."""

    scene = param.Selector(default=SCENES[0].slug, objects=[s.slug for s in SCENES])

    def __init__(
        self, specs: list[SceneSpec] | None = None, query: str | None = None, **params: Any
    ) -> None:
        """``query``: the URL query to start from (default: the session's address bar)."""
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
        self.url_alert = alert_pane("warning")
        self._current: str | None = None
        self.url = UrlWriter(self.url_query)
        self._url_pending = ParsedQuery()
        self.tabs.param.watch(self._on_tab, "active")
        self.param.watch(self._on_scene, "scene")
        self._read_url(query)
        self.show(self.scene)
        self.controls.param.watch(self.url.changed, list(URL_PARAMETERS))
        self.param.watch(self.url.changed, "scene")
        self.url.flush()

    # -- URL ---------------------------------------------------------------------------
    def _scene_declarations(self) -> dict[str, dict[str, Any]]:
        out = {}
        for spec in self.specs:
            try:
                cls = spec.load()
                out[spec.slug] = {n: cls.declaration(n) for n in cls.url_parameters}
            except Exception:  # a broken scene has no URL parameters
                out[spec.slug] = {}
        return out

    def _scene_presets(self) -> dict[str, list[str]]:
        out = {}
        for spec in self.specs:
            try:
                out[spec.slug] = list(getattr(spec.load(), "presets", {}))
            except Exception:
                out[spec.slug] = []
        return out

    def _read_url(self, query: str | None) -> None:
        """Parse the query (ours, not ``location.sync``'s) and apply what is valid.

        The controls and the scene are set at once; a scene's own values and the preset wait
        until that scene is built (:meth:`ensure`).  Ignored keys are listed in the warning.
        """
        if query is None:
            loc = pn.state.location
            query = (loc.search or "") if loc is not None else ""
        controls = {n: DECLARATIONS[n] for n in URL_PARAMETERS}
        parsed = parse_query(query, controls, self._scene_declarations(), self._scene_presets())
        self._url_pending = parsed
        self.apply_url_values(self.controls, parsed.controls)
        if parsed.scene is not None:
            self.scene = parsed.scene
        self._show_ignored(parsed.ignored)

    def _show_ignored(self, ignored: list[tuple[str, str]]) -> None:
        text = warning_text(ignored)
        if text:
            self.url_alert.object = text
            self.url_alert.visible = True

    def apply_url_values(self, target: param.Parameterized, values: dict[str, Any]) -> list[str]:
        """Apply values (URL text or Python values) one by one through their declarations.

        Returns the (escaped) messages of the refused ones, also shown in the warning above
        the tabs.
        """
        bad: list[tuple[str, str]] = []
        for name, value in values.items():
            try:
                decl = self._declaration(target, name)
                v = decl.parse(value)
                if getattr(target, name) != v:
                    setattr(target, name, v)
            except (ValueError, KeyError) as exc:
                bad.append((name, str(exc)))
        self._show_ignored(bad)
        return [warning_text([b]) for b in bad]

    @staticmethod
    def _declaration(target: param.Parameterized, name: str) -> Any:
        if isinstance(target, Controls):
            return DECLARATIONS[name]
        return type(target).declaration(name)

    def _apply_scene_url(self, slug: str, scene: Any) -> None:
        """Apply the URL's preset (first) and values of the scene ``slug`` once it is built."""
        parsed = self._url_pending
        if parsed.preset is not None and slug == self.scene:
            label = preset_ids(scene.presets)[parsed.preset]
            parsed.preset = None
            scene.preset.value = label  # applies the preset
            # explicit values win over the preset's: the link shows what was on screen
            self.apply_url_values(self.controls, parsed.controls)
        own = parsed.scenes.pop(slug, {})
        if own:
            self.apply_url_values(scene, own)

    def url_query(self) -> str:
        """The query string of the current state (scene, preset, controls, built scenes)."""
        pairs: list[tuple[str, str]] = [("scene", self.scene)]
        current = self.scenes.get(self.scene)
        if current is not None and current.preset.value in current.presets:
            ids = {v: k for k, v in preset_ids(current.presets).items()}
            pairs.append(("preset", ids[current.preset.value]))
        for name in URL_PARAMETERS:
            text = format_value(DECLARATIONS[name], getattr(self.controls, name))
            if text is not None:
                pairs.append((name, text))
        for spec in self.specs:
            scene = self.scenes.get(spec.slug)
            for name in getattr(scene, "url_parameters", ()):
                text = format_value(scene.declaration(name), getattr(scene, name))
                if text is not None:
                    pairs.append((url_key(spec.slug, name), text))
        step = getattr(getattr(self, "lecture", None), "step", 0)
        if step:
            pairs.append(("lecture", str(step)))
        return encode(pairs)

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
                    f"**This scene could not be loaded.** {escape_text(self.failed[slug], 300)}",
                    alert_type="danger",
                    sizing_mode="stretch_width",
                    disable_math=True,
                )
            ]
            return None
        self.scenes[slug] = scene
        self._apply_scene_url(slug, scene)
        if scene.url_parameters:
            scene.param.watch(self.url.changed, list(scene.url_parameters))
        scene.preset.param.watch(self.url.changed, "value")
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
            if hasattr(scene, "set_in_view"):
                scene.set_in_view(None)  # every figure drawn until the page reports its view
            scene.activate()
        self._watch_figures(scene)
        if self.scene != slug:
            self.scene = slug

    def _watch_figures(self, scene: Any) -> None:
        """Have the page report which of ``scene``'s figures are in view (if it gates)."""
        bridge = getattr(self, "bridge", None)
        if bridge is None:
            return
        gates = scene is not None and getattr(scene, "gates_view", False)
        ids = [f.id for f in scene.figures] if gates else []
        if bridge.figures != ids:
            bridge.figures = ids

    def _on_view(self, ids: frozenset[str]) -> None:
        """The page's report of the figures in view, for the shown scene."""
        scene = self.scenes.get(self._current) if self._current else None
        if scene is not None and getattr(scene, "gates_view", False):
            scene.set_in_view(ids)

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
        self.bridge = PageBridge(projector=self.controls.projector, paint_fix=paint_fix_enabled())
        self.bridge.on_view(self._on_view)
        self._watch_figures(self.scenes.get(self._current) if self._current else None)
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
            # no header spinner: Panel's busy state is one for the whole process, so every
            # slider step of any visitor would turn every open page's spinner on and off (two
            # messages to each page per step: a class's load grows with its size squared);
            # the runs that take long show their own progress in their scene
            busy_indicator=None,
        )
        tmpl.config.raw_css.append(PAGE_CSS)
        release_on_destroy(lambda: [*tmpl.main, *tmpl.sidebar, *tmpl.header, *tmpl.modal])
        return tmpl

    def _on_projector(self, event: param.parameterized.Event) -> None:
        self.bridge.projector = bool(event.new)
