"""Breaking size-segregation waves scene (Gajjar et al. 2016, J. Fluid Mech. 794, part 4).

The (ξ, ψ) characteristics diagram of fig. 10 (the two branches of ψ unfolded), the physical
(x, z) concentration of fig. 12 with shocks, semi-shocks, fan and compression edges, particle
paths of fig. 13 (tap the field to launch a large or small particle at that height), the
recirculation-time curve of fig. 16, and a γ strip with the three structures (γ = 1/2, Γ).
"""

from __future__ import annotations

import time
from collections import Counter
from functools import lru_cache
from typing import Any

import numpy as np
import panel as pn
import param
from bokeh.events import Tap
from bokeh.models import Arrow, ColumnDataSource, LabelSet, Span, VeeHead

from segcore.params import PARAMETERS
from segcore.waves.breaking import GAMMA_TAIL, breaking_wave
from segcore.waves.paths import (
    critical_heights,
    default_x_start,
    entry_range,
    particle_path,
    recirculation_times,
)

from ..controls import profile_spec
from ..figures import (
    _DASH,
    FeatureLayer,
    FieldLayer,
    PointLayer,
    csv_download,
    figure_grid,
    make_figure,
    set_data,
)
from ..params import scene_problem, widget_param
from ..plots import columns_to_csv
from ..theme import ACCENT, GREY, INK, SPECIES_STYLE, fmt
from .base import Scene, link_profile_widgets, slider
from .breaking_diffusion import WaveDiffusionLayer
from .cache import cached_flux, cached_profile, rounded

__all__ = ["BreakingScene", "unfold"]

#: Seconds between two updates below which the scene is taken to be dragged.
DRAG_INTERVAL = 0.3
#: Milliseconds after the last drag update at which the full picture is drawn.
REFINE_DELAY_MS = 350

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


def _structure_of(gamma: float) -> str:
    """The breaking-wave structure of the cubic flux (§2 of part 4: γ = 1/2, Γ)."""
    return (
        "convex-lens" if gamma <= 0.5 else "nonconvex-lens" if gamma <= GAMMA_TAIL else "lens-tail"
    )


STRUCTURE_LABEL = {
    "convex-lens": "convex lens (γ ≤ 1/2, fig. 10a)",
    "nonconvex-lens": "non-convex lens (1/2 < γ ≤ Γ, fig. 10b)",
    "lens-tail": "lens-tail (Γ < γ ≤ 1, fig. 10c)",
}


def unfold(sol, psi: np.ndarray, upper: bool) -> np.ndarray:
    """Height in the characteristics diagram: −ψ below z_R, ψ − 2ψ_R above (fig. 10)."""
    psi = np.asarray(psi, dtype=float)
    return psi - 2.0 * sol.frame.psi_R if upper else -psi


_OWN = scene_problem("breaking")

#: Fig. 16 of part 4: the three structures of fig. 12 (γ, dash style), H_up = 0.9,
#: H_down = 0.1, linear profile α = 0.5, S_r = 1; large particles start at x = 0.1888.
FIG16_GAMMAS = ((0.35, "dashed"), (0.65, "dashdot"), (0.9, "solid"))
FIG16_X_START = 0.1888
#: The inset of fig. 16 spans z_enter ∈ [H_down, H_down + this].
FIG16_INSET = 0.012


def entry_heights(sol, species: str, n: int = 40) -> np.ndarray:
    """Entry heights for a recirculation-time curve: clustered at the lower end, and on both
    sides of the critical height Z*_A^l of a lens-tail (figs 15–16 of part 4).

    A quarter of the points are spaced geometrically towards the lower end of the entry
    range (the times rise steeply towards H_down for a lens-tail), the rest evenly; for
    large particles in a lens-tail six points sit within 1e-4 of Z*_A^l, where the curve
    has its corner (paths below it also cross the tail).
    """
    lo, hi = entry_range(sol, species)
    k = max(n // 4, 2)
    frac = np.concatenate([np.geomspace(1e-4, 0.08, k), np.linspace(0.1, 0.98, n - k)])
    z = lo + (hi - lo) * frac
    zc = critical_heights(sol).get("Z_A_large") if species == "large" else None
    if zc is not None and lo < zc - 1e-4 and zc + 1e-4 < hi:
        z = np.concatenate([z, zc + np.array([-1e-4, -1e-5, -1e-6, 1e-6, 1e-5, 1e-4])])
    return np.unique(z)


@lru_cache(maxsize=2)
def fig16_curves(species: str = "large") -> dict[float, dict[str, np.ndarray]]:
    """Recirculation time against entry height for the three structures of fig. 16.

    About 40 particle paths per structure, computed once per process (a few seconds).
    """
    out = {}
    for gam, _ in FIG16_GAMMAS:
        sol = breaking_wave(gamma=gam, alpha=0.5, Hup=0.9, Hdown=0.1, Sr=1.0)
        z = entry_heights(sol, species)
        x0 = FIG16_X_START if species == "large" else default_x_start(sol, species)
        t, _ = recirculation_times(sol, species, z, x0, n=30)
        zc = critical_heights(sol).get("Z_A_large")
        out[gam] = {"z": z, "t": t, "Z_A": np.array([np.nan if zc is None else zc])}
    return out


def _arrow_at_middle(x: np.ndarray, z: np.ndarray) -> tuple[float, float, float, float] | None:
    """(x0, z0, x1, z1) of an arrow halfway along a path (in arc length), pointing onwards.

    The path is ordered in time (segcore's particle paths run from the start line back to
    it); the arrow spans 2 % of the path's length, so its direction is well defined.
    """
    ok = np.isfinite(x) & np.isfinite(z)
    x, z = x[ok], z[ok]
    if x.size < 2:
        return None
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(z)))])
    if s[-1] <= 0.0:
        return None
    a, b = 0.5 * s[-1], 0.52 * s[-1]
    return (
        float(np.interp(a, s, x)),
        float(np.interp(a, s, z)),
        float(np.interp(b, s, x)),
        float(np.interp(b, s, z)),
    )


class BreakingScene(Scene):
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
    presets = {
        "Fig. 12a / 13a: convex lens, γ = 0.35": {
            "family": "cubic",
            "gamma": 0.35,
            "alpha": 0.5,
            "Hup": 0.9,
            "Hdown": 0.1,
            "Sr": 1.0,
            "profile": "linear",
        },
        "Fig. 12b / 13b: non-convex lens, γ = 0.65": {
            "family": "cubic",
            "gamma": 0.65,
            "alpha": 0.5,
            "Hup": 0.9,
            "Hdown": 0.1,
            "Sr": 1.0,
            "profile": "linear",
        },
        "Fig. 12c / 13c: lens-tail, γ = 0.9": {
            "family": "cubic",
            "gamma": 0.9,
            "alpha": 0.5,
            "Hup": 0.9,
            "Hdown": 0.1,
            "Sr": 1.0,
            "profile": "linear",
        },
        "Fig. 16: recirculation times of the three structures (large particles)": {
            "family": "cubic",
            "gamma": 0.9,
            "alpha": 0.5,
            "Hup": 0.9,
            "Hdown": 0.1,
            "Sr": 1.0,
            "profile": "linear",
            "species": "large",
            "fig16": True,
        },
    }
    n_paths = 5
    n_curve = 40

    def _build(self) -> None:
        self.fig_char = make_figure(
            r"characteristics in $$(\xi, \psi)$$  (fig. 10)",
            r"$$\xi$$ (dimensionless)",
            r"$$-\psi$$ (lower), $$\psi - 2\psi_R$$ (upper) (dimensionless)",
        )
        self.char_src = ColumnDataSource({"xs": [], "ys": []})
        self.fig_char.multi_line(
            "xs", "ys", source=self.char_src, line_color="#777777", line_width=0.8
        )
        self.char_features = FeatureLayer(self.fig_char, legend=False)
        self.char_line = Span(
            location=0.0, dimension="width", line_dash="dotted", line_color="#444444"
        )
        self.fig_char.add_layout(self.char_line)
        self.fig_field = make_figure(
            r"$$\phi(x, z)$$ in the wave frame — tap to launch  (figs 12–13)",
            r"$$x$$ (wave frame, dimensionless)",
            r"$$z$$ (dimensionless)",
            tools="tap,pan,wheel_zoom,box_zoom,reset,save",
        )
        self.field = FieldLayer(self.fig_field, contours=False)
        self.field_features = FeatureLayer(self.fig_field)
        self.points = PointLayer(self.fig_field)
        # fig. 13: large-particle paths solid with black arrows, small ones dashed with red
        self.path_src = ColumnDataSource(
            {"xs": [], "ys": [], "species": [], "color": [], "dash": []}
        )
        self.fig_field.multi_line(
            "xs", "ys", source=self.path_src, line_color="color", line_dash="dash", line_width=2
        )
        self.arrow_src = {
            k: ColumnDataSource({"x0": [], "y0": [], "x1": [], "y1": []}) for k in SPECIES_STYLE
        }
        for k, st in SPECIES_STYLE.items():
            head = VeeHead(size=11, fill_color=st["color"], line_color=st["color"])
            self.fig_field.add_layout(
                Arrow(
                    end=head,
                    source=self.arrow_src[k],
                    x_start="x0",
                    y_start="y0",
                    x_end="x1",
                    y_end="y1",
                    line_alpha=0.0,
                )
            )
        self.fig_field.on_event(Tap, self._on_tap)
        self.fig_time = make_figure(
            "recirculation time  (fig. 16)",
            r"$$z^l_{enter}$$ (dimensionless)",
            r"$$t$$ (dimensionless)",
        )
        self.time_src = ColumnDataSource({"z": [], "t": [], "z_exit": []})
        self.fig_time.line(
            "z",
            "t",
            source=self.time_src,
            line_width=2.5,
            color=ACCENT,
            legend_label="current parameters",
        )
        self._build_fig16()
        self.fig_strip = make_figure(
            r"structure against $$\gamma$$",
            r"$$\gamma$$ (flux asymmetry, dimensionless)",
            "",
            height=150,
        )
        self.fig_strip.yaxis.visible = False
        bands = {
            "left": [0.0, 0.5, GAMMA_TAIL],
            "right": [0.5, GAMMA_TAIL, 1.0],
            "color": ["#fde9d2", "#f6c08a", "#e38b4a"],
            "label": ["convex lens", "non-convex lens", "lens-tail"],
        }
        self.strip_src = ColumnDataSource(bands)
        self.fig_strip.quad(
            left="left",
            right="right",
            bottom=0,
            top=1,
            color="color",
            source=self.strip_src,
            legend_field="label",
        )
        self.strip_marker = ColumnDataSource(self._strip_columns())
        self.fig_strip.scatter(
            "x", "y", source=self.strip_marker, size=14, marker="inverted_triangle", color="#111111"
        )
        # the current γ, named beside its marker (left of it when near γ = 1)
        self.strip_label = LabelSet(
            x="x",
            y="y",
            text="label",
            source=self.strip_marker,
            x_offset="dx",
            y_offset=-8,
            text_align="align",
            text_font_size="10pt",
            text_font_style="bold",
        )
        self.fig_strip.add_layout(self.strip_label)
        for v in (0.5, GAMMA_TAIL):
            self.fig_strip.add_layout(
                Span(location=v, dimension="height", line_color="#111111", line_width=2)
            )
        self.structure_label = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))
        # D_r > 0: dashed diffusive contours over φ(x, z) and a station's profile
        self.diffusion = WaveDiffusionLayer(self.fig_field)
        self.figures = [
            self.fig_field,
            self.diffusion.figure,
            self.fig_char,
            self.fig_time,
            self.fig_time_inset,
            self.fig_strip,
        ]
        self.sol = None
        #: what each output was last drawn from (an output is recomputed only if its key moved)
        self._drawn: dict[str, Any] = {}
        #: how many times each output was computed (field, lines, paths, curve, wave)
        self.compute_counts: Counter[str] = Counter()
        self._last_update_time = 0.0
        self._refine_pending = False
        self._refine_doc: Any = None
        #: None: detect a drag (rapid updates inside a server); True/False: force it
        self.force_drag: bool | None = None
        self.fast_path = True

    def _gamma_text(self) -> str:
        return f"current γ = {fmt(self.controls.gamma, 3)}"

    def _strip_columns(self) -> dict[str, list[Any]]:
        """The current-γ marker of the structure strip and its label (inside the frame)."""
        g = float(self.controls.gamma)
        right = g < 0.6
        return {
            "x": [g],
            "y": [0.5],
            "label": [self._gamma_text()],
            "dx": [10.0 if right else -10.0],
            "align": ["left" if right else "right"],
        }

    def _build_fig16(self) -> None:
        """Fig. 16 of part 4: the three structures' curves and the inset near H_down."""
        self.fig_time_inset = make_figure(
            r"inset of fig. 16: $$z^l_{enter}$$ near $$H_{down} = 0.1$$",
            r"$$z^l_{enter}$$ (dimensionless)",
            r"$$t$$ (dimensionless)",
            height=240,
            x_range=(0.1 - 0.04 * FIG16_INSET, 0.1 + FIG16_INSET),
        )
        self.fig_time_inset.visible = False
        self.fig16_src: dict[float, ColumnDataSource] = {}
        self.fig16_inset_src: dict[float, ColumnDataSource] = {}
        self.fig16_renderers: list[Any] = []
        for gam, dash in FIG16_GAMMAS:
            label = f"fig. 16, γ = {gam:g} ({STRUCTURE_LABEL[_structure_of(gam)].split(' (')[0]})"
            for fig, store in (
                (self.fig_time, self.fig16_src),
                (self.fig_time_inset, self.fig16_inset_src),
            ):
                src = ColumnDataSource({"z": [], "t": []})
                r = fig.line(
                    "z",
                    "t",
                    source=src,
                    line_color=INK,
                    line_width=1.8,
                    line_dash=dash,
                    legend_label=label,
                    visible=False,
                )
                store[gam] = src
                self.fig16_renderers.append(r)
        # Z*_A^l of the lens-tail: below it, large grains also cross the tail
        self.fig16_zc = Span(
            location=0.1, dimension="height", line_color=GREY, line_dash="dotted", visible=False
        )
        self.fig_time_inset.add_layout(self.fig16_zc)

    def _draw_fig16(self) -> None:
        """Show or hide fig. 16's reference curves (computed once per process)."""
        on = bool(self.fig16)
        for r in self.fig16_renderers:
            r.visible = on
        self.fig_time_inset.visible = self.fig16_zc.visible = on
        if not on:
            return
        curves = fig16_curves("large")
        for gam, d in curves.items():
            set_data(self.fig16_src[gam], {"z": d["z"], "t": d["t"]})
            near = d["z"] <= 0.1 + FIG16_INSET
            set_data(self.fig16_inset_src[gam], {"z": d["z"][near], "t": d["t"][near]})
        zc = curves[FIG16_GAMMAS[-1][0]]["Z_A"][0]
        if np.isfinite(zc):
            self.fig16_zc.location = float(zc)

    # -- computation ---------------------------------------------------------------------
    def _wave_key(self) -> tuple[Any, ...]:
        c = self.controls
        return (
            c.family,
            rounded(c.gamma),
            profile_spec(c.profile, rounded(c.alpha), rounded(c.beta)),
            rounded(self.Hup),
            rounded(self.Hdown),
            rounded(c.Sr),
        )

    def _wave(self):
        c = self.controls
        prof = cached_profile(profile_spec(c.profile, c.alpha, c.beta))
        return breaking_wave(
            flux=cached_flux(c.family, c.gamma),
            profile=prof,
            Hup=self.Hup,
            Hdown=self.Hdown,
            Sr=c.Sr,
        )

    def default_heights(self, sol, species: str) -> np.ndarray:
        lo, hi = entry_range(sol, species)
        return lo + (hi - lo) * np.linspace(0.1, 0.9, self.n_paths)

    def update(self, changed: set[str]) -> None:
        """Recompute only the outputs whose inputs moved.

        The wave and everything drawn from it (field, lines, points, characteristics, γ
        strip) depend on the wave key; the paths on the wave, the species and the launched
        particles; the recirculation curve (fig. 16) on the wave and the species only.  While
        a slider is dragged the field is drawn at half resolution and the curve is left for
        the release (a timeout redraws both once the drag pauses).
        """
        drag = self._dragging()
        wkey = self._wave_key()
        if self.sol is None or self._drawn.get("wave") != wkey:
            self.sol = self._wave()  # raises ValueError naming the parameter on bad input
            self.compute_counts["wave"] += 1
            self._drawn = {"wave": wkey}
            self._draw_lines()
        shape = (120, 60) if drag else (240, 120)
        if self._drawn.get("field") != shape:
            self._draw_field(*shape)
            self._drawn["field"] = shape
        self._update_diffusion(wkey, not drag)
        pkey = (self.species, tuple((s, float(z)) for s, z in self.launched))
        if self._drawn.get("paths") != pkey:
            self._draw_paths()
            self._drawn["paths"] = pkey
        if self._drawn.get("fig16") != self.fig16:
            self._draw_fig16()
            self._drawn["fig16"] = self.fig16
        if self._drawn.get("curve") != self.species:
            if drag:
                self.fig_time.title.text = (
                    f"recirculation time of {self.species} particles  (fig. 16) — "
                    "redrawn when the slider is released"
                )
            else:
                self._draw_curve()
                self._drawn["curve"] = self.species

    def _update_diffusion(self, wkey: tuple[Any, ...], full: bool) -> None:
        """The D_r > 0 overlay (nothing computed or drawn at D_r = 0); coarser while dragging."""
        Dr = rounded(PARAMETERS["Dr"].check(self.controls.Dr))  # ValueError names D_r
        if Dr == 0.0:
            self.diffusion.clear()
            return
        # the station was checked against its declaration by check_own
        self.diffusion.update(self.sol, wkey, Dr, rounded(self.station), full, self._xlim())

    def _dragging(self) -> bool:
        """True while a slider is dragged (updates less than DRAG_INTERVAL apart, in a server).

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
        """Timeout callback: full-resolution field and the fig. 16 curve once the drag paused."""
        from panel.io.state import set_curdoc

        doc = self._refine_doc
        self._refine_pending = False
        if time.monotonic() - self._last_update_time < DRAG_INTERVAL:
            self._refine_pending = True  # still dragging: look again later
            doc.add_timeout_callback(self._refine, REFINE_DELAY_MS)
            return
        self._last_update_time = 0.0  # the next update is not part of a drag
        if self.active:
            with set_curdoc(doc):  # so that pn.io.hold() and Panel see this session
                self.refresh({"refine"})
        else:  # hidden meanwhile: draw the full picture when the tab is shown again
            self.stale.add("refine")

    def _xlim(self) -> tuple[float, float]:
        """The x extent of the drawn field (the lens and, for a lens-tail, its tail)."""
        sol = self.sol
        x0, x1 = sol.x_range(0.1)
        if not np.isfinite(x0):
            x0 = sol.frame.x_of_xi(sol.struct.xi_A) - 1.5 * sol.values["lens_length"]
        return float(x0), float(x1)

    def _draw_field(self, nx: int, nz: int) -> None:
        sol = self.sol
        x0, x1 = self._xlim()
        x, z, phi = sol.raster(nx, nz, xlim=(x0, x1))
        self.field.update({"image": [phi], "x": [x0], "y": [0.0], "dw": [x1 - x0], "dh": [1.0]})
        self.compute_counts["field"] += 1

    def _draw_lines(self) -> None:
        sol = self.sol
        fr = sol.frame
        phys = sol.to_physical()
        lines: dict[str, dict[str, list]] = {}
        clines: dict[str, dict[str, list]] = {}
        for ft_p, ft in zip(phys.features, sol.features, strict=True):
            ok = np.isfinite(ft_p.xi)
            d = lines.setdefault(ft.kind, {"xs": [], "ys": [], "name": []})
            (
                d["xs"].append(list(ft_p.xi[ok])),
                d["ys"].append(list(ft_p.psi[ok])),
                d["name"].append(ft.name),
            )
            c = clines.setdefault(ft.kind, {"xs": [], "ys": [], "name": []})
            up = sol.branch.get(ft.name, False)
            (
                c["xs"].append(list(ft.xi[ok])),
                c["ys"].append(list(unfold(sol, ft.psi[ok], up))),
                c["name"].append(ft.name),
            )
        self.field_features.update(lines)
        self.char_features.update(clines)
        pts = {k: v for k, v in phys.points.items() if np.isfinite(v[0])}
        self.points.update(
            {
                "x": [v[0] for v in pts.values()],
                "y": [v[1] for v in pts.values()],
                "label": list(pts),
            },
            xlim=self._xlim(),
            ylim=(0.0, 1.0),
        )
        chars = sol.characteristics(24)
        self.char_src.data = {
            "xs": [list(c.xi) for c in chars],
            "ys": [list(unfold(sol, c.psi, sol.branch.get(c.name, False))) for c in chars],
        }
        self.char_line.location = -fr.psi_R
        if self.strip_marker.data["x"] != [self.controls.gamma]:
            self.strip_marker.data = self._strip_columns()
        v = sol.values
        wl = v["wave_length"]
        self.structure_label.object = (
            f"**Structure:** {STRUCTURE_LABEL[sol.structure]} — lens length {v['lens_length']:.4g}, "
            f"wave length {'∞' if not np.isfinite(wl) else f'{wl:.4g}'}, u_wave = {v['u_wave']:.4g}, "
            f"z_R = {v['z_R']:.4g}"
        )
        self.compute_counts["lines"] += 1

    def _draw_paths(self) -> None:
        sol = self.sol
        items = [(self.species, float(z)) for z in self.default_heights(sol, self.species)]
        items += [(s, float(z)) for s, z in self.launched]
        xs, ys, sp, col, dash = [], [], [], [], []
        arrows = {k: {"x0": [], "y0": [], "x1": [], "y1": []} for k in SPECIES_STYLE}
        for s, z in items:
            lo, hi = entry_range(sol, s)
            if not lo < z < hi:
                continue
            p = particle_path(sol, s, z, n=60)
            xs.append(list(p.x)), ys.append(list(p.z)), sp.append(s)
            col.append(SPECIES_STYLE[s]["color"])
            dash.append(list(_DASH[SPECIES_STYLE[s]["dash"]]))
            head = _arrow_at_middle(np.asarray(p.x, float), np.asarray(p.z, float))
            if head is not None:  # halfway along the path, in the direction of motion
                for key, v in zip(("x0", "y0", "x1", "y1"), head, strict=True):
                    arrows[s][key].append(v)
        self.path_src.data = {"xs": xs, "ys": ys, "species": sp, "color": col, "dash": dash}
        for k, src in self.arrow_src.items():
            src.data = arrows[k]
        self.compute_counts["paths"] += 1

    def _draw_curve(self) -> None:
        sol = self.sol
        zz = entry_heights(sol, self.species, self.n_curve)
        t, ze = recirculation_times(sol, self.species, zz, default_x_start(sol, self.species), n=30)
        self.time_src.data = {"z": zz, "t": t, "z_exit": ze}
        self.fig_time.title.text = f"recirculation time of {self.species} particles  (fig. 16)"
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
        self.profile_widgets = {"alpha": slider(c, "alpha"), "beta": slider(c, "beta")}
        link_profile_widgets(c, self.profile_widgets)  # α, β only for their profile
        return [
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
            pn.widgets.RadioButtonGroup.from_param(self.param.species, sizing_mode="stretch_width"),
        ]

    # -- export --------------------------------------------------------------------------
    def csv_field(self) -> str:
        """The plotted φ(x, z) raster in long form."""
        d = self.field.source.data
        img = np.asarray(d["image"][0], dtype=float)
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
            csv_download(self.csv_field, "breaking_wave_field.csv", "φ(x, z) (CSV)"),
            csv_download(self.csv_paths, "breaking_wave_paths.csv", "paths (CSV)"),
            csv_download(self.csv_times, "recirculation_times.csv", "fig. 16 (CSV)"),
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
