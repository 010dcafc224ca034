"""What the breaking-wave scene draws, memoised (Gajjar et al. 2016, J. Fluid Mech. 794, part 4).

Every output of :class:`~.breaking.BreakingScene` is a pure function of the rounded wave key
``(family, γ, profile spec, H_up, H_down, S_r)`` (:meth:`~.breaking.BreakingScene._wave_key`)
and of a few scene values, so it lives in a bounded LRU cache shared by every session (the
solutions are immutable, the cached arrays read-only):

- :func:`~.breaking_diffusion.cached_wave`: the exact D_r = 0 wave of part 4 §2;
- :func:`cached_lines`: the feature lines of fig. 12 in (x, z), those of the characteristics
  diagram of fig. 10 (the two branches of ψ unfolded, with 24 characteristics (2.6)), the
  named points and the structure's summary;
- :func:`cached_field`: the raster φ(x, z) of fig. 12;
- :func:`cached_paths`: the particle paths (3.3) of fig. 13 with an arrow halfway along each;
- :func:`cached_curve`: the recirculation times of fig. 16, in :data:`CURVE_PARTS` parts that
  the neighbour prefetch computes one per event-loop turn.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from segcore.waves.paths import default_x_start, entry_range, particle_path, recirculation_times

from ..figures import _DASH
from ..theme import SPECIES_STYLE
from .breaking_diffusion import cached_wave
from .breaking_figures import STRUCTURE_LABEL, entry_heights, unfold
from .cache import MAXSIZE, shared_cache

__all__ = ["CURVE_PARTS", "N_CHARACTERISTICS", "cached_wave", "wave_xlim", "cached_lines",
           "cached_field", "default_heights", "cached_paths", "curve_part", "cached_curve",
           "arrow_at_middle", "warm_tasks"]  # fmt: skip

#: Characteristics drawn in the (ξ, ψ) diagram (fig. 10).
N_CHARACTERISTICS = 24
#: Particle paths drawn by default (fig. 13), at 10 % … 90 % of the entry range.
N_PATHS = 5
#: Entry heights of the recirculation-time curve (fig. 16).
N_CURVE = 40
#: Parts of the recirculation-time curve (every CURVE_PARTS-th entry height each).
CURVE_PARTS = 4


def wave_xlim(sol: Any) -> tuple[float, float]:
    """The x extent of the drawn field (the lens and, for a lens-tail, its tail).

    At γ = 1 the tail has no upstream end (ξ_F = −∞): the field then starts 1.5 lens
    lengths upstream of A.
    """
    x0, x1 = sol.x_range(0.1)
    if not (np.isfinite(x0) and np.isfinite(x1)):
        x0 = sol.frame.x_of_xi(sol.struct.xi_A) - 1.5 * sol.values["lens_length"]
        end = sol.frame.x_of_xi(sol.domain[1])
        x1 = end + 0.1 * (end - x0)
    return float(x0), float(x1)


def _extent(lines: dict[str, dict[str, list]]) -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1) of all finite nodes of ``lines``."""
    xs = [np.asarray(a, float) for d in lines.values() for a in d["xs"]]
    ys = [np.asarray(a, float) for d in lines.values() for a in d["ys"]]
    x, y = np.concatenate(xs), np.concatenate(ys)
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    return float(x.min()), float(x.max()), float(y.min()), float(y.max())


def _summary(sol: Any) -> str:
    v = sol.values
    wl = v["wave_length"]
    return (
        f"**Structure:** {STRUCTURE_LABEL[sol.structure]} — lens length {v['lens_length']:.4g}, "
        f"wave length {'∞' if not np.isfinite(wl) else f'{wl:.4g}'}, u_wave = {v['u_wave']:.4g}, "
        f"z_R = {v['z_R']:.4g}"
    )


@shared_cache(MAXSIZE)
def cached_lines(wkey: tuple[Any, ...]) -> dict[str, Any]:
    """Lines of both plots, the named points, the diagram's extent and the summary text.

    ``field``/``char``: ``{kind: {xs, ys, name}}`` of the (x, z) plot and of the (ξ, ψ)
    diagram (ψ unfolded: −ψ below z_R, ψ − 2ψ_R above, fig. 10).
    """
    sol = cached_wave(*wkey)
    phys = sol.to_physical()
    lines: dict[str, dict[str, list]] = {}
    clines: dict[str, dict[str, list]] = {}
    for ft_p, ft in zip(phys.features, sol.features, strict=True):
        ok = np.isfinite(ft_p.xi)
        d = lines.setdefault(ft.kind, {"xs": [], "ys": [], "name": []})
        d["xs"].append(ft_p.xi[ok]), d["ys"].append(ft_p.psi[ok]), d["name"].append(ft.name)
        c = clines.setdefault(ft.kind, {"xs": [], "ys": [], "name": []})
        up = sol.branch.get(ft.name, False)
        c["xs"].append(ft.xi[ok]), c["ys"].append(unfold(sol, ft.psi[ok], up))
        c["name"].append(ft.name)
    chars = sol.characteristics(N_CHARACTERISTICS)
    clines["characteristic"] = {
        "xs": [np.asarray(c.xi, float) for c in chars],
        "ys": [unfold(sol, c.psi, sol.branch.get(c.name, False)) for c in chars],
        "name": [c.name for c in chars],
    }
    pts = {k: v for k, v in phys.points.items() if np.isfinite(v[0])}
    return {
        "field": lines,
        "char": clines,
        "char_extent": _extent(clines),
        "points": {
            "x": [v[0] for v in pts.values()],
            "y": [v[1] for v in pts.values()],
            "label": list(pts),
        },  # fmt: skip
        "xlim": wave_xlim(sol),
        "psi_R": float(sol.frame.psi_R),
        "summary": _summary(sol),
    }


@shared_cache(48)
def cached_field(wkey: tuple[Any, ...], nx: int, nz: int) -> dict[str, Any]:
    """The raster φ(x, z) of fig. 12 on ``nx`` × ``nz`` points over the drawn x extent."""
    sol = cached_wave(*wkey)
    x0, x1 = wave_xlim(sol)
    _, _, phi = sol.raster(nx, nz, xlim=(x0, x1))
    phi.setflags(write=False)
    return {"image": [phi], "x": [x0], "y": [0.0], "dw": [x1 - x0], "dh": [1.0]}


def default_heights(sol: Any, species: str) -> np.ndarray:
    """The entry heights of the default paths: 10 % … 90 % of the species' entry range."""
    lo, hi = entry_range(sol, species)
    return lo + (hi - lo) * np.linspace(0.1, 0.9, N_PATHS)


def arrow_at_middle(x: np.ndarray, z: np.ndarray) -> tuple[float, float, float, float] | None:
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


@shared_cache(MAXSIZE)
def cached_paths(
    wkey: tuple[Any, ...], species: str, launched: tuple[tuple[str, float], ...]
) -> dict[str, Any]:
    """Fig. 13: the default paths of ``species`` and the launched ones, with their arrows.

    ``paths``: the columns of the path lines (large solid, small dashed); ``arrows``: species →
    the columns of its arrows (black for large, red for small particles).
    """
    sol = cached_wave(*wkey)
    items = [(species, float(z)) for z in default_heights(sol, species)] + list(launched)
    paths: dict[str, list] = {"xs": [], "ys": [], "species": [], "color": [], "dash": []}
    arrows = {k: {"x0": [], "y0": [], "x1": [], "y1": []} for k in SPECIES_STYLE}
    for s, z in items:
        lo, hi = entry_range(sol, s)
        if not lo < z < hi:
            continue
        p = particle_path(sol, s, z, n=60)
        style = SPECIES_STYLE[s]
        for k, v in zip(("xs", "ys", "species", "color"), (list(p.x), list(p.z), s,
                                                          style["color"]), strict=True):  # fmt: skip
            paths[k].append(v)
        paths["dash"].append(list(_DASH[style["dash"]]))
        head = arrow_at_middle(np.asarray(p.x, float), np.asarray(p.z, float))
        if head is not None:  # halfway along the path, in the direction of motion
            for k, v in zip(("x0", "y0", "x1", "y1"), head, strict=True):
                arrows[s][k].append(v)
    return {"paths": paths, "arrows": arrows}


@shared_cache(MAXSIZE)
def curve_part(wkey: tuple[Any, ...], species: str, k: int) -> tuple[np.ndarray, ...]:
    """Part ``k`` of :func:`cached_curve`: every :data:`CURVE_PARTS`-th entry height."""
    sol = cached_wave(*wkey)
    zz = entry_heights(sol, species, N_CURVE)[k::CURVE_PARTS]
    t, ze = recirculation_times(sol, species, zz, default_x_start(sol, species), n=30)
    return zz, t, ze


def cached_curve(wkey: tuple[Any, ...], species: str) -> dict[str, np.ndarray]:
    """Fig. 16 at the current parameters: recirculation time and exit height (3.3)."""
    parts = [curve_part(wkey, species, k) for k in range(CURVE_PARTS)]
    n = sum(p[0].size for p in parts)
    out = {name: np.empty(n) for name in ("z", "t", "z_exit")}
    for k, part in enumerate(parts):
        for name, v in zip(out, part, strict=True):
            out[name][k::CURVE_PARTS] = v
    return out


def warm_tasks(
    wkey: tuple[Any, ...], species: str, launched: tuple[tuple[str, float], ...],
    shape: tuple[int, int],
) -> list[tuple[Any, ...]]:  # fmt: skip
    """What an update to ``wkey`` draws, as short calls (one per event-loop turn)."""
    return [
        (cached_lines, wkey),
        (cached_field, wkey, *shape),
        (cached_paths, wkey, species, launched),
        *((curve_part, wkey, species, k) for k in range(CURVE_PARTS)),
    ]
