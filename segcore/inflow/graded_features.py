"""Feature curves and characteristics of the normally graded inflow solution.

Gajjar & Gray (2014), J. Fluid Mech. 757 (part 2 of the reference), §6, figs 10 and 13:
shocks (thick solid), semi-shocks (dot-dashed), fan edges (dashed) and characteristics.

Each feature is kept as an exact parametric curve t ↦ (ξ(t), ψ(t)) over [a, b] (for the
crossings of :meth:`GradedSolution.crossings`) and sampled into a :class:`Feature`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from .._typing import FloatArray
from ..roots import anderson_bjorck
from ..solution import Feature
from .graded_geometry import GradedGeometry

if TYPE_CHECKING:
    from .graded_fan import ClosedFormEF, FanShock

__all__ = ["build_features", "characteristics_factory"]

Param = Callable[[FloatArray], tuple[FloatArray, FloatArray]]


def _segment(p0: tuple[float, float], p1: tuple[float, float]) -> tuple[Param, float, float]:
    def fn(t: FloatArray) -> tuple[FloatArray, FloatArray]:
        t = np.asarray(t, dtype=float)
        return p0[0] + t * (p1[0] - p0[0]), p0[1] + t * (p1[1] - p0[1])

    return fn, 0.0, 1.0


def default_xi_end(geo: GradedGeometry) -> float:
    """The default domain end: 1.25 times the last structure distance (ξ_F, ξ_C, ξ_B)."""
    if geo.uniform:
        return 1.25 * geo.xi_F if 0.0 < geo.xi_F < math.inf else 1.0
    base = max(v for v in (geo.xi_F, geo.xi_C, geo.xi_B, geo.xi_C_formula) if math.isfinite(v))
    if not math.isfinite(geo.xi_F):
        ends = [geo.xi_C, geo.xi_C_formula, geo.pts.get("E", (0.0, 0.0))[0], geo.xi_B]
        base = 2.5 * max(v for v in ends if math.isfinite(v))
    return 1.25 * base


def _enter(xi: Callable[[Any], Any], lo: float, hi: float, xi_end: float) -> float:
    """The s in [lo, hi] where a shock ξ(s), decreasing towards ``hi``, crosses ξ_end.

    Sampled to bracket the first sample inside, then solved exactly, so that the curve
    reaches the domain end (the semi-shock structure's EF when F is at infinity).
    """
    ss = np.linspace(lo, hi, 2001)
    inside = np.nonzero(xi(ss) <= xi_end)[0]
    if inside.size == 0:
        return hi
    i = int(inside[0])
    if i == 0:
        return lo
    g = lambda s, _idx: np.asarray(xi(s), dtype=float) - xi_end  # noqa: E731
    r = float(anderson_bjorck(g, np.array([ss[i - 1]]), np.array([ss[i]]))[0])
    for _ in range(64):  # the curve must start at ξ ≥ ξ_end to cross the domain's last line
        if float(xi(np.array([r]))[0]) >= xi_end or r <= lo:
            break
        r = float(np.nextafter(r, lo))
    return r


def _on_shock(sh: FanShock | ClosedFormEF) -> Param:
    """The parametrisation s → (ξ, ψ) of one shock of DEFD."""

    def fn(s: FloatArray) -> tuple[FloatArray, FloatArray]:
        return sh.xi(s), sh.psi(s)

    return fn


def build_features(
    geo: GradedGeometry, n: int = 241, xi_min: float | None = None
) -> tuple[list[Feature], dict[str, tuple[Param, float, float]], float]:
    """Feature curves (kind-tagged, with the paper's names), their parametrisations, ξ_end.

    ξ_end is :func:`default_xi_end`, or ``xi_min`` if that is larger.
    """
    pfn: dict[str, tuple[Param, float, float]] = {}
    kinds: dict[str, str] = {}
    finite_F = math.isfinite(geo.xi_F)
    xi_end = default_xi_end(geo)
    if xi_min is not None:
        xi_end = max(xi_end, float(xi_min))
    if geo.uniform:
        return [], pfn, xi_end
    A, B, F = geo.pts["A"], geo.pts["B"], geo.pts["F"]
    pfn["AB"] = _segment(A, B)
    kinds["AB"] = "fan-edge"
    nonconvex = geo.structure != "convex"
    C_ac = (geo.xi_C_formula, 1.0) if geo.variant is None else geo.pts["E"]
    pfn["AC" if geo.variant is None else "AE"] = _segment(A, C_ac)
    kinds["AC" if geo.variant is None else "AE"] = "semi-shock" if nonconvex else "fan-edge"

    def centred(which: str) -> Param:
        def fn(s: FloatArray) -> tuple[FloatArray, FloatArray]:
            s = np.asarray(s, dtype=float)
            x = geo.xi_bf(s) if which == "b" else geo.xi_cf(s)
            return x, geo.on_char(s, x)

        return fn

    if geo.structure != "nonconvex-semi-shock":
        pfn["BF"] = (centred("b"), 0.0, geo.phi_F)
        pfn["CF"] = (centred("c"), geo.phi_F, geo.s_top)
        kinds.update(BF="shock", CF="shock")
    else:
        fan = geo.fan
        pD, pE = geo.phi_D, geo.phi_E
        assert fan is not None and pD is not None and pE is not None  # set by _semi_shock
        pfn["BD"] = (centred("b"), 0.0, pD)
        kinds["BD"] = "shock"
        pfn["DE"] = (lambda s: (fan.xi_DE(s), fan.psi_DE(s)), pD, pE)
        kinds["DE"] = "semi-shock"
        if geo.variant is None:
            pfn["CE"] = (centred("c"), pE, geo.s_top)
            kinds["CE"] = "shock"
        names = ["EF"] if geo.variant is None else ["CF", "EC"][-len(geo.shocks) :]
        for name, (lo, hi, sh) in zip(names, geo.shocks, strict=True):
            smin = lo
            if not finite_F:  # F at infinity: stop the curve at the domain end
                smin = _enter(sh.xi, lo, hi, xi_end)
            pfn[name] = (_on_shock(sh), smin, hi)
            kinds[name] = "shock"
        D = geo.pts["D"]
        Fe = F if finite_F else (xi_end, D[1])
        pfn["DF"] = _segment(D, Fe)
        kinds["DF"] = "fan-edge"
    if finite_F:
        pfn["FG"] = _segment(F, (xi_end, F[1]))
        kinds["FG"] = "shock"
    feats = []
    for name, (fn, a, b) in pfn.items():
        x, p = fn(np.linspace(a, b, n))
        feats.append(Feature(name, kinds[name], x, p))
    return feats, pfn, xi_end


def characteristics_factory(
    geo: GradedGeometry, phi: Callable[[Any, Any], Any], xi_end: float
) -> Callable[[int], list[Feature]]:
    """``characteristics(n)``: straight characteristics of every region, cut where they end.

    Each line is sampled and kept up to the first sample at which φ differs from the value
    it carries (the end on a shock or a semi-shock), as drawn in figs 10 and 13.
    """
    f, pa, Sr = geo.flux, geo.psiA, geo.Sr

    def build(n: int) -> list[Feature]:
        if geo.uniform:
            return []
        starts: list[tuple[float, float, float, float]] = []  # ξ0, ψ0, slope, value
        k = max(int(n), 2)
        for s in np.linspace(0.0, geo.s_top, k):  # centred fan (6.2)
            starts.append((0.0, pa, -Sr * float(f.dF(s)), float(s)))
        for p0 in np.linspace(0.0, pa, max(k // 3, 2))[1:-1]:  # initial large layer
            starts.append((0.0, float(p0), -Sr * float(f.dF(0.0)), 0.0))
        for p0 in np.linspace(pa, 1.0, max(k // 3, 2))[1:-1]:  # initial small layer
            starts.append((0.0, float(p0), -Sr * float(f.dF(1.0)), 1.0))
        for x0 in np.linspace(geo.xi_C, xi_end, max(k // 3, 2))[1:]:  # final large layer
            starts.append((float(x0), 1.0, -Sr * float(f.dF(0.0)), 0.0))
        for x0 in np.linspace(geo.xi_B, xi_end, max(k // 3, 2))[1:]:  # final small layer
            starts.append((float(x0), 0.0, -Sr * float(f.dF(1.0)), 1.0))
        if geo.fan is not None and geo.phi_D is not None:  # non-centred fan DEFD (6.19)
            fan = geo.fan
            for s in np.linspace(geo.phi_D, geo.s_cfan_split, max(k // 2, 2)):
                x0 = float(fan.xi_DE(s))
                starts.append(
                    (x0, float(fan.psi_DE(s)), -Sr * float(f.dF(fan.p(s))), float(fan.p(s)))
                )
        st = np.array(starts)
        m = 400
        t = np.linspace(0.0, 1.0, m)[None, :]
        x = st[:, :1] + t * (xi_end - st[:, :1])
        p = st[:, 1:2] + st[:, 2:3] * (x - st[:, :1])
        # nudge off the start so the first sample is inside its region
        xe = x + 1e-9 * (xi_end + 1.0)
        pe = st[:, 1:2] + st[:, 2:3] * (xe - st[:, :1])
        inside = (pe >= -1e-12) & (pe <= 1.0 + 1e-12)
        ph = phi(xe, np.clip(pe, 0.0, 1.0))
        good = inside & (np.abs(ph - st[:, 3:4]) < 1e-6)
        good[:, 0] = True
        run = np.cumprod(good, axis=1).astype(bool)
        out = []
        for j in range(st.shape[0]):
            last = int(run[j].sum())
            if last < 2:
                continue
            out.append(Feature(f"char{j}", "characteristic", x[j, :last], p[j, :last]))
        return out

    return build
