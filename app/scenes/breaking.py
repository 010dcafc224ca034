"""Breaking size-segregation waves scene (Gajjar et al. 2016, J. Fluid Mech. 794, part 4).

The (ξ, ψ) characteristics diagram of fig. 10 (the two branches of ψ unfolded), the physical
(x, z) concentration of fig. 12 with shocks, semi-shocks, fan and compression edges, particle
paths of fig. 13 (tap the field to launch a large or small particle at that height), the
recirculation-time curve of fig. 16, and a γ strip with the three structures (γ = 1/2, Γ).
"""

from __future__ import annotations

from collections import Counter
from functools import partial
from typing import Any

import numpy as np
import panel as pn
import param

from segcore.params import PARAMETERS
from segcore.waves.paths import entry_range

from ..controls import profile_spec
from ..debounce import in_session
from ..figures import csv_download, figure_grid, set_data
from ..params import scene_problem, widget_param
from ..plots import columns_to_csv
from .base import Scene, profile_sliders, slider
from .breaking_data import (
    cached_curve,
    cached_field,
    cached_lines,
    cached_paths,
    cached_wave,
    default_heights,
    warm_tasks,
    wave_xlim,
)
from .breaking_diffusion import prefetch_relaxed
from .breaking_figures import (
    FIG16_GAMMAS,
    BreakingFigures,
    entry_heights,
    fig16_curves,
    unfold,
)
from .cache import rounded
from .drag import DragRefine
from .prefetch import NeighbourPrefetch, Task

__all__ = ["FIG16_GAMMAS", "BreakingScene", "entry_heights", "fig16_curves", "unfold"]

_EXPLANATION = r"""
### Breaking size-segregation waves

In the wave frame (2.1) and the coordinates $$\xi = \hat x,\ \psi = \int_0^{\hat z}\hat u\,d\hat z'$$ (2.4)
the steady segregation equation is $$\partial_\xi\phi - \partial_\psi F(\phi) = 0$$ (2.5), with straight
characteristics $$d\psi/d\xi = -F'(\phi)$$ (2.6) and shocks $$d\psi/d\xi = -[\![F]\!]/[\![\phi]\!]$$ (2.7).
The lens has length $$-4\psi_R = (1-\alpha)(H_{up}-H_{down})^2/S_r$$ (2.16), (2.21); for
Γ = (5+√5)/10 < γ ≤ 1 a tail EFGAE forms upstream (§2.3). Particles follow
$$d\psi^l/d\xi = F/(1-\phi),\ d\psi^s/d\xi = -F/\phi$$ (3.3). **Tap the field** to launch a particle.
With **D_r > 0** the steady wave of (1.1) with remixing is relaxed by finite volumes from the exact
one: dashed contours over the field, and its profile and L1 distance at the station.
"""


_OWN = scene_problem("breaking")

#: The parameters of figs 12, 13 and 16 of part 4 besides the flux (linear profile α = 0.5).
_FIG12 = {"alpha": 0.5, "Hup": 0.9, "Hdown": 0.1, "Sr": 1.0, "profile": "linear"}
#: The sliders that the neighbour prefetch follows (the scene's own: H_up, H_down).
_PREFETCHED = ("gamma", "Sr", "alpha", "beta", "Hup", "Hdown")
#: Raster φ(x, z) of the field: on release, and while a slider is dragged.
FULL_SHAPE, DRAG_SHAPE = (240, 120), (120, 60)


class BreakingScene(BreakingFigures, NeighbourPrefetch, DragRefine, Scene):
    """Figs 10, 12, 13 and 16 of part 4, live."""

    # γ, S_r, the profile (α, β) and the flux family are the session's shared controls
    Hup = widget_param(_OWN["Hup"])
    Hdown = widget_param(_OWN["Hdown"])
    species = widget_param(_OWN["species"])
    station = widget_param(_OWN["station"])
    launched = param.List(default=[], label="launched particles (species, z)")
    fig16 = param.Boolean(
        False, label="fig. 16: recirculation times of the three structures (a few seconds)"
    )

    watch = ("gamma", "alpha", "beta", "Sr", "Dr", "profile", "family")
    local_watch = ("Hup", "Hdown", "species", "launched", "fig16", "station")
    url_parameters = ("Hup", "Hdown", "species", "station")
    own_params = _OWN
    explanation = _EXPLANATION
    gates_view = True
    presets = {
        "Fig. 12a / 13a: convex lens, γ = 0.35": {"family": "cubic", "gamma": 0.35, **_FIG12},
        "Fig. 12b / 13b: non-convex lens, γ = 0.65": {"family": "cubic", "gamma": 0.65, **_FIG12},
        "Fig. 12c / 13c: lens-tail, γ = 0.9": {"family": "cubic", "gamma": 0.9, **_FIG12},
        "Fig. 16: recirculation times of the three structures (large particles)": {
            "family": "cubic",
            "gamma": 0.9,
            **_FIG12,
            "species": "large",
            "fig16": True,
        },
    }

    def _build(self) -> None:
        self._build_figures()
        self.sol = None
        #: what each output was last drawn from (an output is redrawn only if its key moved)
        self._last: dict[str, Any] = {}
        #: how many times each output was drawn anew (field, lines, paths, curve, wave), from
        #: the shared caches or computed
        self.compute_counts: Counter[str] = Counter()
        self._prefetch_token: object = None
        self._prefetch_prev: dict[str, float] = {}
        self._init_drag()

    # -- computation ---------------------------------------------------------------------
    def _wave_key(self, **moved: float) -> tuple[Any, ...]:
        """The rounded key of the wave; ``moved`` replaces some values (the prefetch's)."""
        c = self.controls
        v = {"gamma": c.gamma, "alpha": c.alpha, "beta": c.beta, "Sr": c.Sr,
             "Hup": self.Hup, "Hdown": self.Hdown, **moved}  # fmt: skip
        return (
            c.family,
            rounded(v["gamma"]),
            profile_spec(c.profile, rounded(v["alpha"]), rounded(v["beta"])),
            rounded(v["Hup"]),
            rounded(v["Hdown"]),
            rounded(v["Sr"]),
        )

    def default_heights(self, sol, species: str) -> np.ndarray:
        """The entry heights of the default paths (:func:`~.breaking_data.default_heights`)."""
        return default_heights(sol, species)

    def _paths_key(self) -> tuple[str, tuple[tuple[str, float], ...]]:
        return self.species, tuple((s, float(z)) for s, z in self.launched)

    def update(self, changed: set[str]) -> None:
        """Redraw only the outputs whose inputs moved, from the shared caches.

        The wave and everything drawn from it (field, lines, points, characteristics, γ
        strip) depend on the wave key; the paths on the wave, the species and the launched
        particles; the recirculation curve (fig. 16) on the wave and the species only.  While
        a slider is dragged the field is drawn at half resolution and the curve is left for
        the release, which redraws both (:mod:`.drag`).
        """
        drag = self._drag_update()
        wkey = self._wave_key()
        sol = cached_wave(*wkey)  # raises ValueError naming the parameter on bad input
        # a preset or a new structure frames the figures anew
        reframe = self.reframe or (self.sol is not None and sol.structure != self.sol.structure)
        self.sol = sol
        if self._last.get("wave") != wkey:
            self.compute_counts["wave"] += 1
            self._last = {"wave": wkey, "fig16": self._last.get("fig16")}  # fig. 16 is fixed
            self._draw_lines(wkey, reframe)
        self._draw_shown_lines(wkey)
        shape = DRAG_SHAPE if drag else FULL_SHAPE
        if self._last.get("field") != shape and self.shows(self.fig_field):
            self.field.update(dict(cached_field(wkey, *shape)))
            self._last["field"] = shape
            self.compute_counts["field"] += 1
        self._update_diffusion(wkey, not drag)
        pkey = self._paths_key()
        if self._last.get("paths") != pkey and self.shows(self.fig_field):
            self._draw_paths(wkey, pkey)
            self._last["paths"] = pkey
        if self._last.get("fig16") != self.fig16:
            self._draw_fig16()
            self._fit_time(force=True)  # fig. 16's curves shown or hidden
            self._last["fig16"] = self.fig16
        if self._last.get("curve") != self.species and self.shows(self.fig_time):
            if drag:
                self.fig_time.title.text = (
                    f"recirculation time of {self.species} particles  (fig. 16) — "
                    "redrawn when the slider is released"
                )
            else:
                self._draw_curve(wkey, reframe)
                self._last["curve"] = self.species
        self._schedule_prefetch(changed, not drag)

    def _update_diffusion(self, wkey: tuple[Any, ...], full: bool) -> None:
        """The D_r > 0 overlay (nothing computed or drawn at D_r = 0); coarser while dragging."""
        Dr = rounded(PARAMETERS["Dr"].check(self.controls.Dr))  # ValueError names D_r
        if Dr == 0.0:
            self.diffusion.clear()
            return
        if not self.shows(self.fig_field, self.diffusion.figure):
            return  # drawn when φ(x, z) comes into view
        # the station was checked against its declaration by check_own
        self.diffusion.update(wkey, Dr, rounded(self.station), full, self._xlim())

    def _refined(self, doc: Any) -> None:
        """The slider was released after a drag: full-resolution field and the fig. 16 curve."""
        if self.active:
            in_session(doc, self.refresh, {"refine"})
        else:  # hidden meanwhile: draw the full picture when the tab is shown again
            self.stale.add("refine")

    # -- prefetch ------------------------------------------------------------------------
    def _schedule_prefetch(self, changed: set[str], full: bool) -> None:
        """After a one-slider step, compute the next step either way into the caches.

        As in :meth:`.inflow_common.InflowScene._schedule_prefetch`: only in a server, after
        a full-resolution update, the step ahead (in the direction of motion) first, one
        short call per event-loop turn (:func:`~.breaking_data.warm_tasks`); a newer update
        cancels it (:class:`~.prefetch.NeighbourPrefetch`).  D_r is prefetched too: with
        D_r > 0 and the overlay shown, each neighbour's diffusive wave is relaxed on the
        worker pool (:meth:`_prefetch_relaxed`), and so are D_r's neighbours when the page
        opens: both at D_r > 0, the first step up at D_r = 0.  That one is relaxed once per
        wave and process (the cache is shared), so a class opening the default page pays
        one relaxation of 130–230 ms, on a worker, instead of a cold first D_r step for its
        first visitor; after a step of another slider at D_r = 0 nothing is relaxed (one
        relaxation per step of every visitor would be too much work for a slider most do
        not touch).
        """

        def owner(name: str) -> Any:
            return self if name in self.param else self.controls

        tasks: list[Task] = []
        Dr, shown = rounded(self.controls.Dr), self.shows(self.fig_field, self.diffusion.figure)
        moved = self._neighbours(changed, (*_PREFETCHED, "Dr"), owner, full)
        if "*" in changed and not moved:  # a page opened: its D_r steps (at D_r = 0, one)
            moved = self._neighbours({"Dr"}, ("Dr",), owner, full)
        for name, v in moved:
            if name == "Dr":  # the same wave, relaxed at the neighbouring D_r
                self._prefetch_relaxed(self._wave_key(), rounded(v), shown)
                continue
            wkey = self._wave_key(**{name: v})
            for fn, *args in warm_tasks(wkey, *self._paths_key(), FULL_SHAPE):
                tasks.append((wkey, partial(fn, *args)))
            self._prefetch_relaxed(wkey, Dr, shown)  # with D_r > 0 the step relaxes it too
        self._queue_prefetch(tasks)

    def _prefetch_relaxed(self, wkey: tuple[Any, ...], Dr: float, shown: bool) -> None:
        """The diffusive wave of a neighbouring step, on the worker pool (too long a call for
        a turn of the loop); moot once a newer update came (:func:`prefetch_relaxed`)."""
        if not shown or Dr <= 0.0:
            return
        token = self._prefetch_token
        prefetch_relaxed(wkey, Dr, lambda: token is self._prefetch_token and self.active)

    # -- drawing -------------------------------------------------------------------------
    def _xlim(self) -> tuple[float, float]:
        """The x extent of the drawn field (the lens and, for a lens-tail, its tail)."""
        return wave_xlim(self.sol)

    def _draw_lines(self, wkey: tuple[Any, ...], reframe: bool) -> None:
        """A new wave: the ranges and the summary at once; its lines in each figure in view."""
        d = cached_lines(wkey)
        x0, x1, y0, y1 = d["char_extent"]
        room = self.frame_room  # a load leaves room; a preset, a new structure frame tightly
        self.char_ranges[0].fit(x0, x1, force=reframe, room=room)
        self.char_ranges[1].fit(y0, y1, force=reframe, room=room)
        self.field_range.fit(*d["xlim"], force=reframe, room=room)
        self.set_text(self.structure_label, d["summary"])
        self.compute_counts["lines"] += 1

    def _draw_shown_lines(self, wkey: tuple[Any, ...]) -> None:
        """The wave's lines and points in the figures in view (the others keep theirs and
        are drawn when they come back: their keys stay behind)."""
        d = cached_lines(wkey)
        if self._last.get("field_lines") != wkey and self.shows(self.fig_field):
            self.field_features.update(d["field"])
            pts = {k: list(v) for k, v in d["points"].items()}  # never alias a cached list
            self.points.update(pts, xlim=d["xlim"], ylim=(0.0, 1.0))
            self._last["field_lines"] = wkey
        if self._last.get("char_lines") != wkey and self.shows(self.fig_char):
            self.char_features.update(d["char"])
            self.char_line.location = -d["psi_R"]
            self._last["char_lines"] = wkey
        if self.shows(self.fig_strip):
            set_data(self.strip_marker, self._strip_columns())

    def _draw_paths(self, wkey: tuple[Any, ...], pkey: tuple[Any, ...]) -> None:
        d = cached_paths(wkey, *pkey)
        set_data(self.path_src, {k: list(v) for k, v in d["paths"].items()})
        for k, src in self.arrow_src.items():
            set_data(src, {c: list(v) for c, v in d["arrows"][k].items()})
        self.compute_counts["paths"] += 1

    def _draw_curve(self, wkey: tuple[Any, ...], reframe: bool) -> None:
        set_data(self.time_src, cached_curve(wkey, self.species))
        self.fig_time.title.text = f"recirculation time of {self.species} particles  (fig. 16)"
        self._fit_time(reframe, room=self.frame_room)
        self.compute_counts["curve"] += 1

    def launch(self, z: float) -> None:
        """Launch a particle of the selected species at height z (what a tap does)."""
        self.launched = [*self.launched, (self.species, float(z))][-10:]

    def _on_tap(self, event: Any) -> None:
        if self.sol is None or event.y is None:
            return
        lo, hi = entry_range(self.sol, self.species)
        if lo < event.y < hi:
            self.launch(event.y)
        else:
            self.show_error(f"{self.species} particles enter between z = {lo:.3g} and {hi:.3g}")

    # -- layout --------------------------------------------------------------------------
    def sidebar(self) -> list[Any]:
        c = self.controls
        self.profile_widgets = profile_sliders(c)  # α, β only for their profile
        return self.drag_sliders(
            [
                self.preset,
                slider(c, "gamma"),
                self.profile_widgets["alpha"],
                slider(c, "Sr"),
                *(slider(self, k) for k in ("Hup", "Hdown")),
                slider(c, "Dr", format="0[.]0000"),
                slider(self, "station"),
                pn.widgets.Select.from_param(c.param.profile, sizing_mode="stretch_width"),
                self.profile_widgets["beta"],
                pn.widgets.Select.from_param(c.param.family, sizing_mode="stretch_width"),
                pn.widgets.RadioButtonGroup.from_param(
                    self.param.species, sizing_mode="stretch_width"
                ),
            ]
        )

    # -- export --------------------------------------------------------------------------
    def csv_field(self) -> str:
        """The plotted φ(x, z) raster in long form (φ as computed; the plot gets its colours)."""
        d = self.field.source.data
        img = np.asarray(self.field.values, dtype=float)
        nz, nx = img.shape
        x = d["x"][0] + d["dw"][0] * np.linspace(0.0, 1.0, nx)
        z = np.linspace(0.0, 1.0, nz)
        X, Z = np.meshgrid(x, z)
        return columns_to_csv(
            {"x": X.ravel(), "z": Z.ravel(), "phi": img.ravel()}, header=self.structure_label.object
        )

    def csv_paths(self) -> str:
        """The plotted particle paths (one row per sample)."""
        d = self.path_src.data
        rows: dict[str, list[Any]] = {"path": [], "species": [], "x": [], "z": []}
        for k, (xs, zs, sp) in enumerate(zip(d["xs"], d["ys"], d["species"], strict=True)):
            rows["path"] += [k] * len(xs)
            rows["species"] += [sp] * len(xs)
            rows["x"] += list(xs)
            rows["z"] += list(zs)
        return columns_to_csv(rows, header=self.structure_label.object)

    def csv_times(self) -> str:
        """The recirculation-time curve (fig. 16)."""
        return columns_to_csv(dict(self.time_src.data), header=f"{self.species} particles")

    def main(self) -> Any:
        downloads = pn.Row(
            csv_download(
                self.csv_field, "breaking_wave_field.csv", "φ(x, z) (CSV)", before=self.draw_all
            ),
            csv_download(
                self.csv_paths, "breaking_wave_paths.csv", "paths (CSV)", before=self.draw_all
            ),
            csv_download(
                self.csv_times, "recirculation_times.csv", "fig. 16 (CSV)", before=self.draw_all
            ),
        )
        return pn.Column(
            self.alert,
            pn.pane.Markdown(self.explanation, sizing_mode="stretch_width"),
            downloads,
            self.structure_label,
            figure_grid(
                [self.diffusion.pane if f is self.diffusion.figure else f for f in self.figures],
                min_px=520,
            ),
            sizing_mode="stretch_width",
        )
