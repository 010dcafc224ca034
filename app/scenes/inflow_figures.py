"""Figures of the two inflow scenes (Gajjar & Gray 2014, part 2 §§5–6).

The solution plots — the (ξ, ψ) characteristics diagram (figs 7 and 10 of part 2) and the
physical (x, z) field (fig. 13) — over the unit interval of ψ or z; the parameter diagrams
(figs 8 and 11) over γ and the inflow parameter, with their shaded regions and the paper's
cases; and the summary curves (ξ_F(φ₀) of fig. 9, the ratio ξ_C/ξ_B of (6.28)–(6.29)).
"""

from __future__ import annotations

from typing import Any

from bokeh.models import ColumnDataSource

from ..figures import make_figure

__all__ = [
    "REGION_COLOURS",
    "curve_figure",
    "diagram_figure",
    "mark_paper_cases",
    "shade_regions",
    "solution_figure",
]

#: ψ and z axes: the unit interval and a margin for the points on the walls.
_UNIT_RANGE = (-0.03, 1.03)


def solution_figure(title: str, xlabel: str, ylabel: str) -> Any:
    """A solution plot: ψ or z over the unit interval, ξ or x over the window (set later)."""
    return make_figure(title, xlabel, ylabel, x_range=(0.0, 1.0), y_range=_UNIT_RANGE)


#: Fill colours of the three regions of a parameter diagram (figs 8 and 11 of part 2).
REGION_COLOURS = ("#fde9d2", "#f6c08a", "#e38b4a")


def diagram_figure(title: str, ylabel: str) -> Any:
    """A parameter diagram over γ ∈ [0, 1] and an inflow parameter ∈ [0, 1]; a tap picks."""
    return make_figure(
        title,
        r"$$\gamma$$ (flux asymmetry, dimensionless)",
        ylabel,
        tools="tap,pan,wheel_zoom,reset,save",
        x_range=(-0.01, 1.01),
        y_range=(-0.01, 1.01),
    )


def shade_regions(fig: Any, source: ColumnDataSource, bands: Any) -> None:
    """Fill the regions of a parameter diagram: ``bands`` holds (bottom, top, label) columns."""
    for (bottom, top, label), colour in zip(bands, REGION_COLOURS, strict=True):
        fig.varea("gamma", bottom, top, source=source, fill_color=colour, legend_label=label)


def mark_paper_cases(fig: Any, x: list[float], y: list[float], label: str) -> None:
    """Black crosses at the parameters of the paper's figures of the solutions."""
    fig.scatter(x, y, marker="x", size=12, line_width=2.5, color="#111111", legend_label=label)


def curve_figure(title: str, xlabel: str, ylabel: str, **kwargs: Any) -> Any:
    """A curve against γ or the inflow parameter ∈ [0, 1]; its y axis is fitted later."""
    return make_figure(title, xlabel, ylabel, x_range=(-0.02, 1.02), y_range=(0.0, 1.0), **kwargs)
