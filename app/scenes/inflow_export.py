"""CSV downloads and pinned states of the two inflow scenes (Gajjar & Gray 2014, part 2 §§5–6).

The (ξ, ψ) curves at every node the exact solution has, the (x, z) field at full resolution
and the named points (ξ, ψ and the height z(ψ) of the inverse of the map (4.2)) as CSV; and
the pins that keep the structure lines (shocks, semi-shocks, fan edges) of a state to
compare with the next.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from .. import plots
from ..controls import profile_spec
from ..figures import PinLayer
from ..theme import fmt
from .cache import cached_profile, rounded
from .inflow_cache import cached_characteristics

__all__ = ["InflowExport"]


class InflowExport:
    """CSV and pins, mixed into :class:`~.inflow_common.InflowScene`.

    The scene provides ``controls``, ``problem``, ``inflow_param``, ``key()``,
    ``solution()``, ``_xi_end``, ``n_characteristics``, ``raster_nx``/``raster_nz`` and,
    once built, the layers ``feat_xi``/``feat_xz`` (lines) and ``pins_xi``/``pins_xz``.
    """

    controls: Any
    problem: ClassVar[str]
    inflow_param: ClassVar[str]
    _xi_end: float | None
    feat_xi: Any
    feat_xz: Any
    field_xz: Any
    pins_xi: PinLayer
    pins_xz: PinLayer

    #: the kinds of lines that a pin keeps (the structure; not the characteristics)
    PIN_KINDS = ("shock", "semi-shock", "fan-edge")

    def pin_label(self) -> str:
        """The parameters of the current state, as a pin's label."""
        c = self.controls
        sym = {"phi0": "φ₀", "psiA": "ψ_A"}.get(self.inflow_param, self.inflow_param)
        return (
            f"γ = {fmt(c.gamma, 3)}, {sym} = {fmt(getattr(c, self.inflow_param), 3)}, "
            f"S_r = {fmt(c.Sr, 3)}"
        )

    def pin(self) -> None:
        """Keep the current structure lines (both plots) and the scene's curve, labelled."""
        self.draw_all()  # a figure out of view holds its last picture: pin the current one
        label = self.pin_label()
        for layer, feat in ((self.pins_xi, self.feat_xi), (self.pins_xz, self.feat_xz)):
            lines = feat.lines_by_kind()
            xs = [x for k in self.PIN_KINDS for x in lines[k]["xs"]]
            ys = [y for k in self.PIN_KINDS for y in lines[k]["ys"]]
            names = [n for k in self.PIN_KINDS for n in lines[k]["name"]]
            layer.add(label, xs, ys, names)
        self.pin_extra(label)

    def pin_extra(self, label: str) -> None:
        """Pin the scene's own curve (ξ_F, ξ_C/ξ_B)."""

    def clear_pins(self) -> None:
        """Remove every pin of every figure."""
        for layer in self.pin_layers():
            layer.clear()

    def pin_layers(self) -> list[PinLayer]:
        return [self.pins_xi, self.pins_xz]

    # -- CSV -----------------------------------------------------------------------------
    def _header(self) -> str:
        c = self.controls
        return (
            f"{self.problem} inflow, {self.inflow_param} = {getattr(c, self.inflow_param)}, "
            f"Sr = {c.Sr}, flux {c.family} gamma = {c.gamma}, profile "
            f"{profile_spec(c.profile, c.alpha, c.beta)}"
        )

    def _csv_xi(self) -> str:
        """The (ξ, ψ) curves at every node the solution has (the plot draws a subset)."""
        cols: dict[str, list[Any]] = {"group": [], "curve": [], "name": [], "x": [], "y": []}
        lines = plots.feature_lines(self.solution())
        chars = cached_characteristics(*self.key(), self._xi_end, int(self.n_characteristics))
        lines["characteristic"] = plots.lines_of(chars, None)
        for kind, data in lines.items():
            part = plots.multiline_to_columns(data, kind)
            for k in cols:
                cols[k].extend(part[k])
        cols["xi"] = cols.pop("x")
        cols["psi"] = cols.pop("y")
        return plots.columns_to_csv(cols, header=self._header())

    def _csv_xz(self) -> str:
        d = dict(self.field_xz.source.data)
        sol = self.solution()
        prof = cached_profile(
            profile_spec(
                self.controls.profile, rounded(self.controls.alpha), rounded(self.controls.beta)
            )
        )
        raster = plots.field_raster(sol, prof, int(self.raster_nx), int(self.raster_nz))
        del d
        return plots.columns_to_csv(plots.raster_to_columns(raster), header=self._header())

    def _csv_points(self) -> str:
        sol = self.solution()
        c = self.controls
        prof = cached_profile(profile_spec(c.profile, rounded(c.alpha), rounded(c.beta)))
        names = sorted(sol.points)
        xi = [float(sol.points[k][0]) for k in names]
        psi = [float(sol.points[k][1]) for k in names]
        z = [float(v) for v in prof.z_of_psi(np.asarray(psi))] if names else []
        return plots.columns_to_csv(
            {"point": names, "xi": xi, "psi": psi, "x": xi, "z": z}, header=self._header()
        )
