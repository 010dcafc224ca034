"""The figures of the breaking-wave scene (Gajjar et al. 2016, J. Fluid Mech. 794, part 4).

What :class:`~.breaking.BreakingScene` draws and how: the (ξ, ψ) characteristics diagram of
fig. 10 (the two branches of ψ unfolded), the physical (x, z) concentration of fig. 12 with
shocks, semi-shocks, fan and compression edges, the particle paths of fig. 13 with an arrow
halfway along each, the recirculation-time curves of fig. 16 and its inset, and the γ strip
of the three structures (γ = 1/2, Γ).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import panel as pn
from bokeh.events import Tap
from bokeh.models import Arrow, ColumnDataSource, LabelSet, Span, VeeHead

from segcore.waves.breaking import GAMMA_TAIL, breaking_wave
from segcore.waves.paths import (
    critical_heights,
    default_x_start,
    entry_range,
    recirculation_times,
)

from ..figures import (
    FieldLayer,
    FittedRange,
    MergedFeatureLayer,
    PointLayer,
    live,
    make_figure,
    set_data,
)
from ..theme import ACCENT, GREY, INK, SPECIES_STYLE, fmt
from .breaking_diffusion import WaveDiffusionLayer
from .cache import shared_cache

__all__ = [
    "FIG16_GAMMAS",
    "STRUCTURE_LABEL",
    "BreakingFigures",
    "entry_heights",
    "fig16_curves",
    "unfold",
]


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


@shared_cache(2)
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


#: The 24 characteristics of the (ξ, ψ) diagram: thin grey lines under the features.
CHAR_STYLE = {"line_width": 0.8, "line_dash": "solid", "line_color": "#777777", "line_alpha": 1.0}
#: Room left when a slider step refits an axis (:class:`~app.figures.FittedRange`): a tenth of
#: the data's span on each side, and six times the last step's growth on a side that grew, so
#: a wave that lengthens with γ stays inside for about six more steps (the axes are then not
#: repainted); a preset or a new structure frames the data tightly.
HEADROOM, LOOKAHEAD = 0.1, 6.0
#: Axes of the unit interval (z of the field, the structure strip) with a margin.
_UNIT = (-0.02, 1.02)


def _finite_span(*arrays: Any) -> tuple[float, float]:
    """(min, max) of the finite values of ``arrays`` ((nan, nan) if there are none)."""
    v = np.concatenate([np.asarray(a, dtype=float).ravel() for a in arrays])
    v = v[np.isfinite(v)]
    return (float(v.min()), float(v.max())) if v.size else (np.nan, np.nan)


class BreakingFigures:
    """The figures of :class:`~.breaking.BreakingScene`, built once (a mixin).

    What a slider moves is drawn live (:func:`~app.figures.live`) over fixed axes that the
    server fits to the data (:class:`~app.figures.FittedRange`); the feature lines of each
    plot are one source (:class:`~app.figures.MergedFeatureLayer`).  The scene draws the
    current wave into them; this class shows or hides the reference curves of fig. 16 and
    fits the axes of the recirculation-time plots.  The scene provides ``controls`` (γ),
    ``fig16`` (show fig. 16), ``reframe`` and ``_on_tap`` (a tap on the field).
    """

    def _build_figures(self) -> None:
        """All figures, in the order of the page (the field and its D_r > 0 station first)."""
        self._build_char()
        self._build_field()
        self._build_time()
        self._build_fig16()
        self._build_strip()
        self.structure_label = pn.pane.Markdown("", sizing_mode="stretch_width", margin=(0, 10))
        # D_r > 0: dashed diffusive contours over φ(x, z) and a station's profile
        self.diffusion = WaveDiffusionLayer(self.fig_field)
        # the merged lines scale their per-line widths themselves (projector mode)
        self.line_layers = [self.field_features, self.char_features]
        self.figures = [
            self.fig_field,
            self.diffusion.figure,
            self.fig_char,
            self.fig_time,
            self.fig_time_inset,
            self.fig_strip,
        ]

    def _build_char(self) -> None:
        """The characteristics diagram of fig. 10 with the level of z_R, −ψ_R (dotted)."""
        self.fig_char = make_figure(
            r"characteristics in $$(\xi, \psi)$$  (fig. 10)",
            r"$$\xi$$ (dimensionless)",
            r"$$-\psi$$ (lower), $$\psi - 2\psi_R$$ (upper) (dimensionless)",
            x_range=(0.0, 1.0),
            y_range=(0.0, 1.0),
        )
        # the characteristics ("characteristic") first: drawn under the features
        kinds = ("characteristic", "shock", "semi-shock", "fan-edge", "compression-edge")
        self.char_features = MergedFeatureLayer(
            self.fig_char, kinds=(*kinds, "boundary"), legend=False,
            styles={"characteristic": CHAR_STYLE},
        )  # fmt: skip
        self.char_features.make_live()
        self.char_line = Span(
            location=0.0, dimension="width", line_dash="dotted", line_color="#444444"
        )
        self.fig_char.add_layout(self.char_line)
        live(self.char_line)
        self.char_ranges = (
            FittedRange(self.fig_char.x_range, pad=0.02, headroom=HEADROOM, lookahead=LOOKAHEAD),
            FittedRange(self.fig_char.y_range, pad=0.02, headroom=HEADROOM, lookahead=LOOKAHEAD),
        )

    def _build_field(self) -> None:
        """φ(x, z) of fig. 12 with its lines and points and the paths of fig. 13; tap to launch."""
        self.fig_field = make_figure(
            r"$$\phi(x, z)$$ in the wave frame — tap to launch  (figs 12–13)",
            r"$$x$$ (wave frame, dimensionless)",
            r"$$z$$ (dimensionless)",
            tools="tap,pan,wheel_zoom,box_zoom,reset,save",
            x_range=(0.0, 1.0),
            y_range=_UNIT,
        )
        self.field = FieldLayer(self.fig_field, contours=False, codes=True)
        self.field_features = MergedFeatureLayer(self.fig_field)
        self.points = PointLayer(self.fig_field)
        for layer in (self.field, self.field_features, self.points):
            layer.make_live()
        self.field_range = FittedRange(
            self.fig_field.x_range, pad=0.02, headroom=HEADROOM, lookahead=LOOKAHEAD
        )
        self._build_paths()
        self.fig_field.on_event(Tap, self._on_tap)

    def _build_paths(self) -> None:
        """Fig. 13: large-particle paths solid with black arrows, small ones dashed with red."""
        self.path_src = ColumnDataSource(
            {"xs": [], "ys": [], "species": [], "color": [], "dash": []}
        )
        live(
            self.fig_field.multi_line(
                "xs", "ys", source=self.path_src, line_color="color", line_dash="dash", line_width=2
            )
        )
        self.arrow_src = {
            k: ColumnDataSource({"x0": [], "y0": [], "x1": [], "y1": []}) for k in SPECIES_STYLE
        }
        for k, st in SPECIES_STYLE.items():
            head = VeeHead(size=11, fill_color=st["color"], line_color=st["color"])
            arrow = Arrow(
                end=head,
                source=self.arrow_src[k],
                x_start="x0",
                y_start="y0",
                x_end="x1",
                y_end="y1",
                line_alpha=0.0,
            )
            self.fig_field.add_layout(arrow)
            live(arrow)

    def _build_time(self) -> None:
        """The recirculation time against the entry height at the current parameters."""
        self.fig_time = make_figure(
            "recirculation time  (fig. 16)",
            r"$$z^l_{enter}$$ (dimensionless)",
            r"$$t$$ (dimensionless)",
            x_range=(0.0, 1.0),
            y_range=(0.0, 1.0),
        )
        self.time_src = ColumnDataSource({"z": [], "t": [], "z_exit": []})
        style = {"line_width": 2.5, "color": ACCENT}
        live(self.fig_time.line("z", "t", source=self.time_src, **style))
        # the legend shows a static twin (a legend entry of the live curve repaints it)
        self.fig_time.line([np.nan], [np.nan], legend_label="current parameters", **style)
        self.time_ranges = tuple(
            FittedRange(r, headroom=HEADROOM, lookahead=LOOKAHEAD)
            for r in (self.fig_time.x_range, self.fig_time.y_range)
        )

    def _build_strip(self) -> None:
        """The structures against γ (§2: γ = 1/2, Γ) with the current γ marked."""
        self.fig_strip = make_figure(
            r"structure against $$\gamma$$",
            r"$$\gamma$$ (flux asymmetry, dimensionless)",
            "",
            height=150,
            x_range=_UNIT,
            y_range=_UNIT,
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
        marker = self.fig_strip.scatter(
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
        live(marker, self.strip_label)
        for v in (0.5, GAMMA_TAIL):
            self.fig_strip.add_layout(
                Span(location=v, dimension="height", line_color="#111111", line_width=2)
            )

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
            y_range=(0.0, 1.0),
        )
        self.inset_range = FittedRange(self.fig_time_inset.y_range)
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
        near = [s.data["t"] for s in self.fig16_inset_src.values()]
        self.inset_range.fit(*_finite_span(*near), force=True)

    def _fit_time(self, force: bool = False, room: bool = False) -> None:
        """Fit the axes of the recirculation-time plot to its curves (fig. 16's if shown);
        ``force``: frame them anew (a load, a preset, a new structure), exactly or with
        ``room`` (:meth:`app.figures.FittedRange.fit`)."""
        srcs = [self.time_src, *(self.fig16_src.values() if self.fig16 else ())]
        spans = [_finite_span(*(s.data[c] for s in srcs)) for c in ("z", "t")]
        for rng, span in zip(self.time_ranges, spans, strict=True):
            rng.fit(*span, force=force, room=room)
