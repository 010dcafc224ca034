"""Breaking size-segregation waves scene (Gajjar et al. 2016, J. Fluid Mech. 794, part 4).

The (ξ, ψ) characteristics diagram of fig. 10 (the two branches of ψ unfolded), the physical
(x, z) concentration of fig. 12 with shocks, semi-shocks, fan and compression edges, particle
paths of fig. 13 (tap the field to launch a large or small particle at that height), the
recirculation-time curve of fig. 16, and a γ strip with the three structures (γ = 1/2, Γ).
"""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np
import panel as pn
import param

from segcore.params import PARAMETERS
from segcore.waves.breaking import breaking_wave
from segcore.waves.paths import default_x_start, entry_range, particle_path, recirculation_times

from ..controls import profile_spec
from ..figures import _DASH, csv_download, figure_grid
from ..params import scene_problem, widget_param
from ..plots import columns_to_csv
from ..theme import SPECIES_STYLE
from .base import Scene, profile_sliders, slider
from .breaking_figures import (
    FIG16_GAMMAS,
    STRUCTURE_LABEL,
    BreakingFigures,
    entry_heights,
    fig16_curves,
    unfold,
)
from .cache import cached_flux, cached_profile, rounded
from .drag import DragRefine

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


class BreakingScene(BreakingFigures, DragRefine, Scene):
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

    n_paths = 5
    n_curve = 40

    def _build(self) -> None:
        self._build_figures()
        self.sol = None
        #: what each output was last drawn from (an output is recomputed only if its key moved)
        self._drawn: dict[str, Any] = {}
        #: how many times each output was computed (field, lines, paths, curve, wave)
        self.compute_counts: Counter[str] = Counter()
        self._init_drag()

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
        drag = self._drag_update()  # schedules the full redraw for when the drag pauses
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

    def _refined(self, doc: Any) -> None:
        """The drag has paused: full-resolution field and the fig. 16 curve."""
        from panel.io.state import set_curdoc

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
        self.profile_widgets = profile_sliders(c)  # α, β only for their profile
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
